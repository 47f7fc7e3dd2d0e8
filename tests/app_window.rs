//! End to end: the real explorer window under Xvfb, driven for some frames, with a
//! screenshot that must show the views.
//!
//! Needs Debian's `xvfb` and a wgpu adapter (Mesa llvmpipe: `libegl1 libgl1-mesa-dri
//! mesa-vulkan-drivers libxkbcommon-x11-0`). Without them the test fails when `CI` is
//! set, and says loudly that it did not run otherwise.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn in_ci() -> bool {
    std::env::var_os("CI").is_some_and(|v| !v.is_empty() && v != "false" && v != "0")
}

/// Not runnable here: fail under CI, else explain and return.
fn unavailable(why: &str) {
    if in_ci() {
        panic!("CI is set but the explorer window cannot be tested: {why}");
    }
    eprintln!("app_window: NOT RUN: {why} (set CI=1 to make this a failure)");
}

fn start_xvfb() -> Result<Xvfb, String> {
    for n in 0..20u32 {
        let num = 90 + (std::process::id() + n) % 400;
        let sock = PathBuf::from(format!("/tmp/.X11-unix/X{num}"));
        if sock.exists() || Path::new(&format!("/tmp/.X{num}-lock")).exists() {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([
                &format!(":{num}"),
                "-screen",
                "0",
                "1600x1000x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("cannot start Xvfb (apt-get install xvfb): {e}"))?;
        let mut x = Xvfb {
            child,
            display: format!(":{num}"),
        };
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(10) {
            if sock.exists() {
                return Ok(x);
            }
            if let Ok(Some(status)) = x.child.try_wait() {
                return Err(format!("Xvfb exited at start: {status}"));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = x.child.kill();
    }
    Err("no free X display for Xvfb".into())
}

fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn explorer_window_shows_the_views() {
    let xvfb = match start_xvfb() {
        Ok(x) => x,
        Err(e) => return unavailable(&e),
    };
    let dir = std::env::temp_dir().join(format!("vtol-app-e2e-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("explorer.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_vtol"))
        .args(["--frames", "8", "--screenshot"])
        .arg(&shot)
        .env("DISPLAY", &xvfb.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("VTOL_CONFIG_DIR", dir.join("config"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the vtol binary starts");
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(180) {
            let _ = child.kill();
            panic!("the explorer did not close after --frames within 180 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("vtol stderr:\n{stderr}");
    if !status.success() && stderr.contains("no usable GPU adapter") {
        return unavailable(
            "no wgpu adapter (install mesa-vulkan-drivers libegl1 libgl1-mesa-dri)",
        );
    }
    assert!(status.success(), "vtol exited with {status}");
    assert!(!stderr.contains("panicked"), "a panic was printed");

    let (w, h, px) = read_png(&shot);
    assert!(w >= 800 && h >= 500, "screenshot is {w}×{h}");
    let at = |x: u32, y: u32| {
        let i = ((y * w + x) * 4) as usize;
        [px[i], px[i + 1], px[i + 2]]
    };
    // Not blank: many pixels differ from the most common (background) colour.
    let bg = at(w / 2, h - 2);
    let differing = (0..h)
        .step_by(2)
        .flat_map(|y| (0..w).step_by(2).map(move |x| (x, y)))
        .filter(|&(x, y)| at(x, y) != bg)
        .count();
    let total = (w as usize / 2) * (h as usize / 2);
    assert!(
        differing * 20 > total,
        "only {differing} of {total} sampled pixels are not background"
    );

    // The root-locus panel (top left of the view area, right of the editor) is
    // drawn by the wgpu renderer: a white plot with time-coloured (viridis) branches.
    let (mut white, mut coloured, mut region) = (0usize, 0usize, 0usize);
    for y in (h / 12)..(h / 3) {
        for x in (w / 3)..(w * 5 / 8) {
            let p = at(x, y);
            region += 1;
            if p.iter().all(|&c| c >= 245) {
                white += 1;
            }
            let (mx, mn) = (
                *p.iter().max().unwrap() as i32,
                *p.iter().min().unwrap() as i32,
            );
            if mx - mn > 60 {
                coloured += 1;
            }
        }
    }
    assert!(
        white * 5 > region && coloured > 300,
        "locus panel: {white} white and {coloured} coloured of {region} pixels"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
