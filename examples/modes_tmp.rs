fn main() {
    for p in std::env::args().skip(1) {
        let s = vtol_transition::scenario::Scenario::from_file(std::path::Path::new(&p)).unwrap();
        let sol = vtol_transition::analysis::solve(&s).unwrap();
        let surf = vtol_transition::views::mode_surface(&sol, &Default::default());
        let (nx, ny) = (surf.nx, surf.ny);
        let h = |ix: usize, iy: usize| surf.heights[iy * nx + ix];
        println!(
            "{p}: y {:?} corners {} {} {} {}",
            surf.y_range,
            h(0, 0),
            h(nx - 1, 0),
            h(0, ny - 1),
            h(nx - 1, ny - 1)
        );
        let tr = &surf.lines_3d[0].points;
        for j in [
            0,
            tr.len() / 4,
            tr.len() / 2,
            3 * tr.len() / 4,
            tr.len() - 1,
        ] {
            println!("  traj {:?}", tr[j]);
        }
    }
}
