fn main() {
    for p in std::env::args().skip(1) {
        let s = vtol_transition::scenario::Scenario::from_file(std::path::Path::new(&p)).unwrap();
        let sol = vtol_transition::analysis::solve(&s).unwrap();
        let m = vtol_transition::views::modes(&sol);
        let d = vtol_transition::views::dominant_mode(&sol);
        let o = vtol_transition::views::oscillatory_mode(&sol);
        print!("{p}: dom={d:?} osc={o:?} ");
        for x in m {
            print!(
                " [{} k={:.3}{:+.3}i share={:.3e}]",
                x.branch, x.k0.re, x.k0.im, x.share
            );
        }
        println!();
    }
}
