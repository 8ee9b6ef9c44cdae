use linedraw_core::io::{load, load_bytes, Format};
use std::path::Path;
#[test]
fn scratch() {
    let d = Path::new("/work/shared/models");
    for f in ["igea.ply", "originals/igea.ply", "originals/stanford-bunny.ply", "originals/elephant.off", "originals/octopus.obj"] {
        let bytes = std::fs::read(d.join(f)).unwrap();
        let fmt = Format::from_path(Path::new(f)).unwrap();
        let (mut bp, mut bl) = (f64::MAX, f64::MAX);
        let mut times = vec![];
        for _ in 0..30 {
            let t = std::time::Instant::now();
            let m = load_bytes(&bytes, fmt, Path::new(f)).unwrap();
            bp = bp.min(t.elapsed().as_secs_f64());
            std::hint::black_box(m);
            let t = std::time::Instant::now();
            let m = load(&d.join(f)).unwrap();
            let e = t.elapsed().as_secs_f64();
            bl = bl.min(e); times.push(e);
            std::hint::black_box(m);
        }
        times.sort_by(|a,b| a.partial_cmp(b).unwrap());
        println!("{f}: parse best {:.2} ms; load() best {:.2} median {:.2} ms", bp*1e3, bl*1e3, times[15]*1e3);
    }
}
#[test]
fn pagefault() {
    let mut best = f64::MAX;
    for _ in 0..30 {
        let t = std::time::Instant::now();
        let mut a: Vec<[u32;3]> = Vec::with_capacity(268686);
        for i in 0..268686u32 { a.push([i, i, i]); }
        let mut b: Vec<[f32;3]> = Vec::with_capacity(134345);
        for i in 0..134345 { b.push([i as f32; 3]); }
        std::hint::black_box((&a, &b));
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("alloc+fill best {:.2} ms", best * 1e3);
}
#[test]
fn parts() {
    let bytes = std::fs::read("/work/shared/models/igea.ply").unwrap();
    let s = String::from_utf8_lossy(&bytes[..400]).to_string();
    let hend = s.find("end_header\n").unwrap() + 11;
    // Vertices only: rewrite face count to 0 (same length by padding spaces isn't possible): build header
    let nv = 134345usize;
    let head_v = "ply\nformat binary_little_endian 1.0\nelement vertex 134345\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    let mut v = head_v.as_bytes().to_vec(); v.extend_from_slice(&bytes[hend..hend + nv*12]);
    let mut best = f64::MAX;
    for _ in 0..30 { let t = std::time::Instant::now(); let r = load_bytes(&v, Format::Ply, Path::new("v")); best = best.min(t.elapsed().as_secs_f64()); std::hint::black_box(r.is_err()); }
    println!("vertices only best {:.2} ms", best*1e3);
}
