//! Profiling aid: encodes a PNG's pixels N times per filter and prints the median time and size.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_rgb8();
    let n: usize = a.get(2).map_or(9, |s| s.parse().unwrap());
    for (name, f) in [
        ("adaptive", png::Filter::Adaptive),
        ("none", png::Filter::NoFilter),
        ("sub", png::Filter::Sub),
        ("up", png::Filter::Up),
        ("paeth", png::Filter::Paeth),
    ] {
        let mut times = Vec::new();
        let mut size = 0;
        for _ in 0..n {
            let mut out = Vec::with_capacity(1 << 22);
            let t = std::time::Instant::now();
            let mut enc = png::Encoder::new(&mut out, img.width(), img.height());
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Fast);
            enc.set_filter(f);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(img.as_raw()).unwrap();
            w.finish().unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            size = out.len();
        }
        times.sort_by(f64::total_cmp);
        println!("{name:9} {:.2} ms  {} bytes", times[n / 2], size);
    }
}
