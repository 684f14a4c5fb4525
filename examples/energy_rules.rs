//! The half-vector rule of `eval::energy` at single cells: for each ALPHA,MU argument, E of the
//! GGX white furnace at each rule (RULES="order,theta,phi;...") in f64 on the CPU twin, against
//! the twin's adaptive quadrature (docs/energy.md, "How"). The whole table's run time against
//! error at several rules is `shadelab bench --energy-only` (docs/energy.md, "Speed").
use shadelab::base::precision::Precision;
use shadelab::eval::energy::{albedo, Rule, Shape};
use shadelab::lab::energy as lib;

fn rules() -> Vec<Rule> {
    let text = std::env::var("RULES").unwrap_or_else(|_| "6,5,2;8,5,2;12,5,2;16,5,2".into());
    text.split(';')
        .map(|r| {
            let v: Vec<usize> = r.split(',').map(|x| x.parse().unwrap()).collect();
            Rule { order: v[0], theta_panels: v[1], phi_panels: v[2] }
        })
        .collect()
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
        eprintln!("usage: energy_rules ALPHA,MU... (the table's run time against error: shadelab bench --energy-only)");
        std::process::exit(2);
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
