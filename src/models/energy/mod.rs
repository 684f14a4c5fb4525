//! Energy: the half-vector rule that integrates a lobe's directional albedo (`rule`, shared
//! with `eval::energy`), and the tables of the multiple-scattering compensation (Kulla and
//! Conty 2017) that the compensated units read (`table`), built once per process in f64 from a
//! unit's twin and kept in the on-disk cache beside the compiled shaders.
pub mod rule;
pub mod table;

pub use table::Table;

/// The GLSL that reads a table from its region of the params buffer (the compensated units
/// include it).
pub const GLSL: (&str, &str) = ("energy_table.glsl", include_str!("energy_table.glsl"));

use crate::base::cache;

/// The cache entries' format tag.
const MAGIC: &[u8; 16] = b"shadelab-energy1";

/// The table of the lobe `lobe` (E of its F = 1 form at roughness r; `shape` as the rule needs
/// it), under `id` (the model and its structural choices): from the cache directory where an entry is, else built with
/// the default rule and stored there.
pub fn cached(id: &str, lobe: &rule::Lobe<'_>, shape: &rule::Shape) -> Table {
    let rule = rule::Rule::DEFAULT;
    let label = format!("{id} {}x{} log-log {rule:?} {}", table::RES_MU, table::RES_R, env!("CARGO_PKG_VERSION"));
    let key = cache::key_of(&[b"energy-table", label.as_bytes()]);
    let path = cache::default_dir().map(|d| d.join(format!("{key}.energy")));
    if let Some(t) = path.as_ref().and_then(|p| cache::read(p, MAGIC, &key)).and_then(|b| Table::from_bytes(&b)) {
        return t;
    }
    // Built on a thread of its own in a pool of its own: evaluations that need the table run
    // on the global pool's workers and wait for it (a OnceLock), so the build's jobs must not
    // need those workers, nor a waiting worker steal them.
    let pool = rayon::ThreadPoolBuilder::new().build();
    let t = std::thread::scope(|s| {
        s.spawn(|| match &pool {
            Ok(p) => p.install(|| Table::build(lobe, &rule, shape)),
            Err(_) => Table::build(lobe, &rule, shape),
        })
        .join()
    })
    .unwrap_or_else(|e| std::panic::resume_unwind(e));
    if let Some(p) = &path {
        cache::store(p, MAGIC, &key, &t.to_bytes());
    }
    t
}

/// Kulla and Conty's tint of the compensation lobe, F_avg^2 E_avg / (1 - F_avg (1 - E_avg))
/// (1 at F_avg = 1).
pub fn tint(f_avg: f64, e_avg: f64) -> f64 {
    f_avg * f_avg * e_avg / (1.0 - f_avg * (1.0 - e_avg))
}

/// 2 int_0^1 F(mu) mu dmu of Schlick's F0 + (1 - F0)(1 - mu)^5: F0 + (1 - F0) / 21
/// (2 int (1 - mu)^5 mu dmu = 2 B(2, 6) = 1/21).
pub fn schlick_average(f0: f64) -> f64 {
    f0 + (1.0 - f0) / 21.0
}

/// What a compensated unit folds on the host at roughness r: 1 / (pi (1 - E_avg~(r))) (0 where
/// E_avg~ is 1, the mirror's limit, where 1 - E~ is 0 too), E_avg~(r), and the table's row
/// and weight at r.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fold {
    pub norm: f64,
    pub e_avg: f64,
    pub row: usize,
    pub fy: f64,
}

impl Fold {
    pub fn at(t: &Table, r: f64) -> Fold {
        let (row, fy) = table::coord(r, table::RES_R);
        let e_avg = t.e_avg(r);
        let norm = if e_avg < 1.0 { 1.0 / (std::f64::consts::PI * (1.0 - e_avg)) } else { 0.0 };
        Fold { norm, e_avg, row, fy }
    }
    /// The compensation lobe without its scale (tint, weights) at <N,L>, <N,V>:
    /// (1 - E~(nl))(1 - E~(nv)) / (pi (1 - E_avg~)).
    pub fn lobe(&self, t: &Table, nl: f64, nv: f64) -> f64 {
        self.norm * t.loss(nl, nv, (self.row, self.fy))
    }
}
