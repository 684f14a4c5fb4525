//! Profiling aid: rasterizes a scene N times at a size and prints each run's time.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let scene = shadelab::scene::Scene::load(std::path::Path::new(&a[1])).unwrap();
    let (w, h, n): (u32, u32, usize) = (a[2].parse().unwrap(), a[3].parse().unwrap(), a[4].parse().unwrap());
    let spin: u64 = a.get(5).map_or(0, |s| s.parse().unwrap());
    let scene = scene.resized(w, h);
    let meshes = shadelab::scene::pipeline::load_meshes(&scene).unwrap();
    let t = std::time::Instant::now();
    // Both cores busy for `spin` ms first.
    rayon::broadcast(|_| while t.elapsed().as_millis() < spin as u128 {});
    let mut times = Vec::new();
    for _ in 0..n {
        let t = std::time::Instant::now();
        let g = shadelab::scene::raster::rasterize(&scene, &meshes);
        times.push(t.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(&g);
    }
    println!("{:?}", times.iter().map(|t| (t * 10.0).round() / 10.0).collect::<Vec<_>>());
}
