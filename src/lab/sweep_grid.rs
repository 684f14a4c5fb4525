//! The sweep sheet's layout for two `--set` axes: one row per value of the second setting, one
//! column per value of the first, each row and column labelled with its key=value. One axis,
//! or three and more, keep the flat sheet (`sweep::run`).
use crate::scene::setting::{self, Setting};

/// The labelled grid of a two-axis sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// "alpha=0.1", ...: the first setting's values, left to right.
    pub cols: Vec<String>,
    /// "multiscatter=false", ...: the second setting's values, top to bottom.
    pub rows: Vec<String>,
}

impl Grid {
    /// Exactly two settings: their grid; otherwise None.
    pub fn of(sets: &[Setting]) -> Option<Grid> {
        let [a, b] = sets else { return None };
        Some(Grid { cols: labels(a), rows: labels(b) })
    }

    /// Where step `k` lies, (row, column): `setting::grid` varies the first setting slowest, so
    /// step k holds the first setting's value k / rows and the second's k % rows.
    pub fn cell(&self, k: usize) -> (usize, usize) {
        let rows = self.rows.len().max(1);
        (k % rows, k / rows)
    }
}

/// "key=value" for each value, the key's last segment (`materials.s.brdfs.0.alpha`: `alpha`).
fn labels(s: &Setting) -> Vec<String> {
    let key = s.key.rsplit('.').next().unwrap_or(&s.key);
    s.values.iter().map(|v| format!("{key}={}", setting::show_among(v, &s.values))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_axes_put_the_first_across_and_the_second_down_with_their_labels() {
        let a = setting::parse("materials.s.brdfs.0.alpha=0.1..0.3:3").unwrap();
        let b = setting::parse("materials.s.brdfs.0.multiscatter=false,true").unwrap();
        let sets = [a.clone(), b.clone()];
        let g = Grid::of(&sets).unwrap();
        assert_eq!(g.cols, ["alpha=0.1", "alpha=0.2", "alpha=0.3"]);
        assert_eq!(g.rows, ["multiscatter=false", "multiscatter=true"]);
        // Every step's cell is the one whose labels name its values, and no two share a cell.
        let combos = setting::grid(&sets);
        let mut seen = std::collections::BTreeSet::new();
        for (k, combo) in combos.iter().enumerate() {
            let (r, c) = g.cell(k);
            assert_eq!(combo[0].1, a.values[c], "step {k}: column {c}");
            assert_eq!(combo[1].1, b.values[r], "step {k}: row {r}");
            assert!(seen.insert((r, c)));
        }
        assert_eq!(seen.len(), 6);
    }

    #[test]
    fn one_axis_or_three_are_not_a_grid() {
        let a = setting::parse("x=1,2").unwrap();
        assert_eq!(Grid::of(std::slice::from_ref(&a)), None);
        assert_eq!(Grid::of(&[a.clone(), a.clone(), a]), None);
    }
}
