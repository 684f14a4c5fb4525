//! The half-vector rule of `eval::energy` against time: with no arguments, the 32 x 32 GGX
//! table (fresnel off) on the device in f32 and on the f64 CPU twin at several rules (RULES=
//! "order,theta,phi;..."), each timed (median of RUNS, default 3) and its largest relative
//! error against the twin's table at a fine rule (order 24); with ALPHA,MU arguments, those
//! cells at each rule against the twin's adaptive quadrature. docs/energy.md reports both.
use shadelab::base::precision::Precision;
use shadelab::eval::energy::{albedo, Rule, Shape};
use shadelab::lab::energy::{self as lib, Options};

fn rules() -> Vec<Rule> {
    let text = std::env::var("RULES").unwrap_or_else(|_| "6,5,2;8,5,2;12,5,2;16,5,2".into());
    text.split(';')
        .map(|r| {
            let v: Vec<usize> = r.split(',').map(|x| x.parse().unwrap()).collect();
            Rule { order: v[0], theta_panels: v[1], phi_panels: v[2] }
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn worst(a: &lib::Table, b: &lib::Table) -> f64 {
    let cells = a.e.iter().flatten().zip(b.e.iter().flatten()).chain(a.e_avg.iter().zip(&b.e_avg));
    cells.map(|(x, y)| (x[0] / y[0] - 1.0).abs()).fold(0.0, f64::max)
}

fn tables(s: &lib::Subject) {
    let runs: usize = std::env::var("RUNS").ok().and_then(|r| r.parse().ok()).unwrap_or(3);
    let hidden = indicatif::ProgressBar::hidden();
    let fine = Options { rule: Rule { order: 24, theta_panels: 5, phi_panels: 2 }, avg_order: 16, ..Default::default() };
    let reference = lib::table(None, s, &fine, Precision::F64, &hidden).unwrap();
    let gpu = shadelab::pass::GpuShader::new(&Default::default()).unwrap();
    println!("| rule (order x theta x phi panels) | nodes per view | device f32 s | device error | CPU f64 s | CPU error |");
    println!("|---|---|---|---|---|---|");
    for rule in rules() {
        let o = Options { rule, ..Default::default() };
        let time = |gpu: Option<&shadelab::pass::GpuShader>, p| {
            let mut t = Vec::new();
            let mut table = None;
            for _ in 0..runs {
                let t0 = std::time::Instant::now();
                table = Some(lib::table(gpu, s, &o, p, &hidden).unwrap());
                t.push(t0.elapsed().as_secs_f64());
            }
            (median(t), worst(&table.unwrap(), &reference))
        };
        let (gs, ge) = time(Some(&gpu), Precision::F32);
        let (cs, ce) = time(None, Precision::F64);
        println!(
            "| {} x {} x {} | {} | {gs:.2} | {ge:.2e} | {cs:.2} | {ce:.2e} |",
            rule.order,
            rule.theta_panels,
            rule.phi_panels,
            rule.nodes_per_view(true)
        );
    }
}

fn main() {
    let s = lib::load("ggx", &[], None).unwrap();
    let cells: Vec<(f64, f64)> = std::env::args()
        .skip(1)
        .map(|a| {
            let (r, m) = a.split_once(',').unwrap();
            (r.parse().unwrap(), m.parse().unwrap())
        })
        .collect();
    if cells.is_empty() {
        return tables(&s);
    }
    for (r, mu) in cells {
        let b = lib::at(&s, r);
        let reference = lib::check_albedo(&b, mu).x;
        println!("alpha {r} mu {mu}: adaptive {reference:.10}");
        for rule in rules() {
            let eval = lib::pair_eval(None, &b, Precision::F64);
            let e = albedo(&eval, &[mu], &rule, &Shape::SYMMETRIC).unwrap()[0].x;
            println!("  {rule:?}: {e:.10} rel {:.2e}", (e / reference - 1.0).abs());
        }
    }
}
