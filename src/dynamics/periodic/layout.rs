//! The flat layout of harmonic coefficients in which the solver writes its vectors and
//! matrices: [a_0 | a_1 b_1 | ... | a_H b_H], the coefficients of the M modes in each slot.

use std::ops::Range;

/// Harmonics 0..=H of M modal coordinates as one flat vector [a_0 | a_1 b_1 | ... | a_H b_H]:
/// the mean of every mode, then per harmonic the cosines of every mode and then their sines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct HarmonicLayout {
    /// M, the modal coordinates.
    pub modes: usize,
    /// H, the highest harmonic.
    pub harmonics: usize,
}

impl HarmonicLayout {
    pub fn new(modes: usize, harmonics: usize) -> Self {
        HarmonicLayout { modes, harmonics }
    }

    /// Length of the flat vector: M (2 H + 1).
    pub fn dim(&self) -> usize {
        self.modes * (2 * self.harmonics + 1)
    }

    /// Index of the cosine coefficient a_k of mode j (for k = 0, the mean).
    pub fn index_cos(&self, k: usize, j: usize) -> usize {
        if k == 0 {
            j
        } else {
            self.modes * (2 * k - 1) + j
        }
    }

    /// Index of the sine coefficient b_k of mode j (k >= 1).
    pub fn index_sin(&self, k: usize, j: usize) -> usize {
        debug_assert!(k >= 1, "harmonic 0 has no sine");
        self.modes * (2 * k) + j
    }

    /// The entries of harmonic k: the M means for k = 0, otherwise the M cosines then the M
    /// sines.
    pub fn block(&self, k: usize) -> Range<usize> {
        if k == 0 {
            0..self.modes
        } else {
            self.index_cos(k, 0)..self.index_sin(k, 0) + self.modes
        }
    }

    /// What the entry at `index` holds: (harmonic, whether it is a sine, mode).
    pub fn entry(&self, index: usize) -> (usize, bool, usize) {
        let m = self.modes;
        if index < m {
            (0, false, index)
        } else {
            let w = index - m;
            (w / (2 * m) + 1, w % (2 * m) >= m, w % m)
        }
    }

    /// The flat vector of coefficients `c[k][j] = (a_k, b_k)` of mode j, harmonics 0..=H
    /// (b_0 is not stored).
    pub fn flatten(&self, c: &[Vec<(f64, f64)>]) -> Vec<f64> {
        let mut v = vec![0.0; self.dim()];
        for (k, ck) in c.iter().enumerate() {
            for (j, &(a, b)) in ck.iter().enumerate() {
                v[self.index_cos(k, j)] = a;
                if k > 0 {
                    v[self.index_sin(k, j)] = b;
                }
            }
        }
        v
    }

    /// The coefficients `c[k][j] = (a_k, b_k)` of a flat vector, harmonics 0..=H (b_0 = 0).
    pub fn unflatten(&self, v: &[f64]) -> Vec<Vec<(f64, f64)>> {
        (0..=self.harmonics)
            .map(|k| {
                (0..self.modes)
                    .map(|j| {
                        if k == 0 {
                            (v[j], 0.0)
                        } else {
                            (v[self.index_cos(k, j)], v[self.index_sin(k, j)])
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every entry is named once, blocks tile the vector in order, and the flat vector and the
    /// coefficients convert into each other.
    #[test]
    fn entries_blocks_and_conversions_agree() {
        let l = HarmonicLayout::new(3, 4);
        assert_eq!(l.dim(), 27);
        let mut seen = vec![false; l.dim()];
        for k in 0..=l.harmonics {
            for j in 0..l.modes {
                let c = l.index_cos(k, j);
                assert_eq!(l.entry(c), (k, false, j));
                assert!(l.block(k).contains(&c) && !seen[c]);
                seen[c] = true;
                if k > 0 {
                    let s = l.index_sin(k, j);
                    assert_eq!(l.entry(s), (k, true, j));
                    assert!(l.block(k).contains(&s) && !seen[s]);
                    seen[s] = true;
                }
            }
        }
        assert!(seen.iter().all(|&s| s));
        let ends: Vec<usize> = (0..=l.harmonics).map(|k| l.block(k).end).collect();
        let starts: Vec<usize> = (1..=l.harmonics).map(|k| l.block(k).start).collect();
        assert_eq!(&ends[..l.harmonics], &starts[..]);
        assert_eq!(ends[l.harmonics], l.dim());
        let v: Vec<f64> = (0..l.dim()).map(|i| i as f64 + 0.5).collect();
        assert_eq!(l.flatten(&l.unflatten(&v)), v);
    }
}
