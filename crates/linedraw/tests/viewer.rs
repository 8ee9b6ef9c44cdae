//! The viewer under a virtual X server (Xvfb) with Mesa's lavapipe: screenshots show a
//! drawing, and keyboard shortcuts sent with xdotool change it as they should.
//!
//! Needs `Xvfb` and `xdotool`; without them the display tests print why and pass, unless
//! `LINEDRAW_REQUIRE_DISPLAY=1` (CI), where they fail. Every wait is for an event (a file
//! appearing, a process exiting, a window being mapped) with a generous deadline that only
//! turns a hang into a failure.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Deadline for any single wait.
const DEADLINE: Duration = Duration::from_secs(120);
/// Window size of the tests, points (Xvfb has one pixel a point).
const SIZE: (usize, usize) = (800, 600);
/// The side panel (320 points) is on the right; the drawing is left of this x.
const DRAWING_RIGHT: usize = SIZE.0 - 330;

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("linedraw-viewer-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// A running Xvfb on a free display (chosen by Xvfb itself through -displayfd).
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

/// Starts Xvfb, or says why not (None: skip).
fn xvfb() -> Option<Xvfb> {
    let required = std::env::var("LINEDRAW_REQUIRE_DISPLAY").is_ok_and(|v| v == "1");
    let missing: Vec<_> = ["Xvfb", "xdotool"]
        .into_iter()
        .filter(|t| !have(t))
        .collect();
    if !missing.is_empty() {
        assert!(
            !required,
            "LINEDRAW_REQUIRE_DISPLAY=1 but {} missing (apt-get install xvfb xdotool)",
            missing.join(" and ")
        );
        println!("skipped: {} not installed", missing.join(" and "));
        return None;
    }
    let mut child = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1024x768x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start Xvfb");
    let out = child.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(out).read_line(&mut line);
        let _ = tx.send(line);
    });
    let line = rx.recv_timeout(DEADLINE).expect("Xvfb reports its display");
    let n = line.trim();
    assert!(
        !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()),
        "Xvfb said '{line}'"
    );
    Some(Xvfb {
        child,
        display: format!(":{n}"),
    })
}

/// The viewer command on the display, with lavapipe.
fn viewer(display: &str, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_linedraw"));
    c.arg("view")
        .args(["--size", &format!("{}x{}", SIZE.0, SIZE.1)])
        .args(args)
        .env("DISPLAY", display)
        .env_remove("WAYLAND_DISPLAY")
        .env("WGPU_BACKEND", "vulkan")
        .env("XDG_RUNTIME_DIR", std::env::temp_dir());
    let lvp = Path::new("/usr/share/vulkan/icd.d/lvp_icd.x86_64.json");
    if lvp.exists() {
        c.env("VK_ICD_FILENAMES", lvp);
    }
    c
}

/// Waits for a child to exit (killing it at the deadline); returns its output.
fn finish(mut child: Child) -> Output {
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > DEADLINE {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Runs a command to its end (bounded by the deadline).
fn run(mut c: Command) -> Output {
    finish(
        c.stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn"),
    )
}

/// Waits for a file to appear (the viewer writes screenshots atomically), failing early if
/// the viewer exits.
fn wait_for_file(path: &Path, viewer: &mut Child) {
    let t0 = Instant::now();
    while !path.exists() {
        if let Some(s) = viewer.try_wait().unwrap() {
            panic!("the viewer exited ({s}) before writing {}", path.display());
        }
        assert!(t0.elapsed() < DEADLINE, "no {} in time", path.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// An RGB screenshot.
struct Shot {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

fn read_png(path: &Path) -> Shot {
    let bytes = std::fs::read(path).unwrap();
    let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    Shot {
        w: info.width as usize,
        h: info.height as usize,
        rgb: buf,
    }
}

/// Pixel statistics of the drawing area.
#[derive(Debug)]
struct Area {
    /// Pixels with every channel below 100 (lines).
    dark: usize,
    /// Bounding box of the dark pixels: x0, y0, x1, y1.
    bbox: (usize, usize, usize, usize),
    /// Pixels neither dark nor near white (shading).
    gray: usize,
    /// Pixels near white (the background).
    white: usize,
}

fn area(s: &Shot) -> Area {
    assert_eq!((s.w, s.h), SIZE, "screenshot size");
    let mut a = Area {
        dark: 0,
        bbox: (usize::MAX, usize::MAX, 0, 0),
        gray: 0,
        white: 0,
    };
    for y in 0..s.h {
        for x in 0..DRAWING_RIGHT {
            let p = &s.rgb[3 * (y * s.w + x)..][..3];
            let max = *p.iter().max().unwrap();
            let min = *p.iter().min().unwrap();
            if max < 100 {
                a.dark += 1;
                a.bbox = (
                    a.bbox.0.min(x),
                    a.bbox.1.min(y),
                    a.bbox.2.max(x),
                    a.bbox.3.max(y),
                );
            } else if min > 240 {
                a.white += 1;
            } else {
                a.gray += 1;
            }
        }
    }
    a
}

/// The sphere's contour: a ring of dark pixels centred in the drawing area, on white.
fn assert_sphere_drawing(a: &Area, what: &str) {
    let total = DRAWING_RIGHT * SIZE.1;
    assert!(a.white > total / 2, "{what}: background not white: {a:?}");
    assert!(a.dark > 1000, "{what}: too few dark pixels: {a:?}");
    let (x0, y0, x1, y1) = a.bbox;
    let (cx, cy) = ((x0 + x1) as f32 / 2.0, (y0 + y1) as f32 / 2.0);
    assert!(
        (cx - DRAWING_RIGHT as f32 / 2.0).abs() < 30.0 && (cy - SIZE.1 as f32 / 2.0).abs() < 30.0,
        "{what}: drawing not centred: {a:?}"
    );
    let (bw, bh) = ((x1 - x0) as f32, (y1 - y0) as f32);
    let side = DRAWING_RIGHT.min(SIZE.1) as f32;
    assert!(
        (bw - bh).abs() < 10.0 && bw > 0.7 * side && bw < side,
        "{what}: not a circle filling the view: {a:?}"
    );
}

#[test]
fn without_a_display_the_viewer_says_so() {
    let out = run({
        let mut c = Command::new(env!("CARGO_BIN_EXE_linedraw"));
        c.args(["view", "builtin:sphere"])
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY");
        c
    });
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("no display"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn screenshots_show_the_drawing_and_keys_change_it() {
    let Some(x) = xvfb() else { return };
    let dir = tmpdir("shots");

    // --frames mode: draw, save, exit 0.
    let shot = dir.join("frames.png");
    let out = run({
        let mut c = viewer(
            &x.display,
            &["builtin:sphere", "--frames", "3", "--screenshot"],
        );
        c.arg(&shot);
        c
    });
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "viewer failed: {err}");
    assert_sphere_drawing(&area(&read_png(&shot)), "--frames screenshot");

    // A load error in --frames mode fails with the file's name instead of waiting.
    let out = run({
        let mut c = viewer(
            &x.display,
            &["/no/such/model.ply", "--frames", "2", "--screenshot"],
        );
        c.arg(dir.join("none.png"));
        c
    });
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("/no/such/model.ply"), "{err}");

    // Interactive: F12 screenshots between keyboard shortcuts.
    let base = dir.join("key.png");
    let mut child = viewer(&x.display, &["builtin:sphere", "--screenshot"])
        .arg(&base)
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the viewer");
    let found = run({
        let mut c = Command::new("xdotool");
        // Only a mapped (viewable) window can take the focus: a window found before it is
        // mapped fails `windowfocus` with BadMatch.
        c.args(["search", "--sync", "--onlyvisible", "--name", "^linedraw"])
            .env("DISPLAY", &x.display);
        c
    });
    let id = String::from_utf8_lossy(&found.stdout)
        .lines()
        .next()
        .expect("the viewer's window")
        .trim()
        .to_string();
    let xdotool = |args: &[&str]| {
        let out = run({
            let mut c = Command::new("xdotool");
            c.args(args).env("DISPLAY", &x.display);
            c
        });
        assert!(out.status.success(), "xdotool {args:?}: {out:?}");
    };
    xdotool(&["windowfocus", "--sync", &id]);
    let numbered = |n: u32| base.with_file_name(format!("key-{n}.png"));

    xdotool(&["key", "F12"]);
    wait_for_file(&numbered(1), &mut child);
    let a1 = area(&read_png(&numbered(1)));
    assert_sphere_drawing(&a1, "first F12 screenshot");

    // E exports the view (to sphere.svg, the default export path) through the render
    // command's code: the same file as `linedraw render` at the view's size.
    xdotool(&["key", "e"]);
    let exported = dir.join("sphere.svg");
    wait_for_file(&exported, &mut child);
    let svg = std::fs::read_to_string(&exported).unwrap();
    let attr = |name: &str| -> String {
        let at = svg.find(&format!(" {name}=\"")).expect("svg size") + name.len() + 3;
        svg[at..].split('"').next().unwrap().to_string()
    };
    let size = format!("{}x{}", attr("width"), attr("height"));
    let rendered = dir.join("render.svg");
    let out = run({
        let mut c = Command::new(env!("CARGO_BIN_EXE_linedraw"));
        c.args(["render", "builtin:sphere", "--size", &size, "-o"])
            .arg(&rendered);
        c
    });
    assert!(out.status.success(), "render: {out:?}");
    assert!(
        svg == std::fs::read_to_string(&rendered).unwrap(),
        "the viewer's export ({size}) differs from linedraw render's"
    );

    // 1 turns contours off: a sphere has no other lines, the drawing goes blank.
    xdotool(&["key", "1", "F12"]);
    wait_for_file(&numbered(2), &mut child);
    let a2 = area(&read_png(&numbered(2)));
    assert!(
        a2.dark * 20 < a1.dark,
        "contours still drawn: {a1:?} then {a2:?}"
    );

    // M turns Lambertian shading on: the sphere's disc turns gray.
    xdotool(&["key", "m", "F12"]);
    wait_for_file(&numbered(3), &mut child);
    let a3 = area(&read_png(&numbered(3)));
    let disc = std::f32::consts::PI * (0.45 * DRAWING_RIGHT.min(SIZE.1) as f32).powi(2);
    assert!(
        a3.gray as f32 > 0.6 * disc && a3.gray > 10 * a2.gray.max(1),
        "no shading: {a2:?} then {a3:?}"
    );

    xdotool(&["key", "q"]);
    let out = finish(child);
    assert!(
        out.status.success(),
        "viewer exit: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
