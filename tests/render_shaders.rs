//! Every WGSL file in `shaders/` parses and validates with naga (the version
//! wgpu 30 uses), with the entry points the pipelines expect, as the renderers
//! build it: the file followed by `shaders/shared/output.wgsl`. Needs no GPU.

use std::path::Path;

#[test]
fn all_shaders_validate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut n = 0;
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("shaders/ exists")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    entries.sort();
    let output = std::fs::read_to_string(dir.join("shared/output.wgsl")).expect("shared shader");
    for path in entries {
        let own = std::fs::read_to_string(&path).expect("readable shader");
        assert!(
            !own.contains("fn encode_output"),
            "{} defines encode_output itself",
            path.display()
        );
        let src = format!("{own}\n{output}");
        let module = naga::front::wgsl::parse_str(&src)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&src)));
        for ep in ["vs_main", "fs_main"] {
            assert!(
                module.entry_points.iter().any(|e| e.name == ep),
                "{} lacks entry point {ep}",
                path.display()
            );
        }
        n += 1;
    }
    assert!(
        n >= 4,
        "expected the line, marker, heatmap and surface shaders, found {n}"
    );
}
