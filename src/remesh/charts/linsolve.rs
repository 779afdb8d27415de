//! Sparse linear solves for the maps (faer): Cholesky for the symmetric
//! positive definite P1 stiffness matrix, LU for the non-symmetric mean-value
//! weights. Several right-hand sides (u and v) share one factorisation.

use faer::prelude::*;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

pub enum Kind {
    /// Symmetric positive definite: only the lower triangle of the entries is used.
    Spd,
    General,
}

/// Solve `A x = b` for each column of `rhs` (`rhs[k]` has length n).
pub fn solve(
    n: usize,
    entries: &[(usize, usize, f64)],
    rhs: &[Vec<f64>],
    kind: Kind,
) -> Result<Vec<Vec<f64>>, String> {
    if n == 0 {
        return Ok(rhs.iter().map(|_| Vec::new()).collect());
    }
    let triplets: Vec<Triplet<usize, usize, f64>> = entries
        .iter()
        .filter(|(i, j, _)| !matches!(kind, Kind::Spd) || i >= j)
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .collect();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
        .map_err(|e| format!("{e:?}"))?;
    let mut b = Mat::<f64>::zeros(n, rhs.len());
    for (k, col) in rhs.iter().enumerate() {
        for (i, &x) in col.iter().enumerate() {
            b[(i, k)] = x;
        }
    }
    let x = match kind {
        Kind::Spd => a
            .sp_cholesky(Side::Lower)
            .map_err(|e| format!("Cholesky failed: {e:?}"))?
            .solve(&b),
        Kind::General => a
            .sp_lu()
            .map_err(|e| format!("LU failed: {e:?}"))?
            .solve(&b),
    };
    let out: Vec<Vec<f64>> = (0..rhs.len())
        .map(|k| (0..n).map(|i| x[(i, k)]).collect())
        .collect();
    if out.iter().flatten().any(|v| !v.is_finite()) {
        return Err("the solution is not finite (singular system)".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tridiagonal_system() {
        // [2 -1 0; -1 2 -1; 0 -1 2] x = [1 0 1] -> x = [1 1 1]
        let e = vec![
            (0, 0, 2.0),
            (1, 1, 2.0),
            (2, 2, 2.0),
            (0, 1, -1.0),
            (1, 0, -1.0),
            (1, 2, -1.0),
            (2, 1, -1.0),
        ];
        for kind in [Kind::Spd, Kind::General] {
            let x = solve(3, &e, &[vec![1.0, 0.0, 1.0]], kind).unwrap();
            for v in &x[0] {
                assert!((v - 1.0).abs() < 1e-12);
            }
        }
    }
}
