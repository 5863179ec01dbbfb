//! The ellipsoid fit as the literal semidefinite program of Kok & Schön (2016), eq. 3-19:
//! `min ‖Mθ‖²` over θ = (A, b, c) subject to `Tr A = 1` and `A ⪰ 0`, solved with
//! clarabel's PSD cone (feature `sdp`). [`super::calibration::fit_ellipsoid_ls`] solves the
//! same problem in closed form when the PSD constraint is inactive, which is the case
//! whenever the samples cover the ellipsoid; this is the reference it is checked against.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Matrix3, Vector3};

use super::calibration::{Ellipsoid, ellipsoid_from_quadric, normal_equations};
use crate::error::{Error, Result};

pub fn fit_ellipsoid_sdp(ys: &[Vector3<f64>]) -> Result<Ellipsoid> {
    let (m, mu, s) = normal_equations(ys)?;
    // Variables x = (A11, A12, A22, A13, A23, A33, b1, b2, b3, c): the matrix entries in
    // clarabel's svec order (upper triangle by columns). θ of the design row is
    // (A11, A22, A33, A12, A13, A23, b, c), so map between the two.
    let theta_of_x = [0usize, 3, 1, 4, 5, 2, 6, 7, 8, 9];
    // Objective ½ xᵀPx with P = 2 Mₓ (upper triangle).
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..10 {
        for i in 0..=j {
            let v = 2.0 * m[(theta_of_x[i], theta_of_x[j])];
            if v != 0.0 {
                pi.push(i);
                pj.push(j);
                pv.push(v);
            }
        }
    }
    let p = CscMatrix::new_from_triplets(10, 10, pi, pj, pv);
    let q = vec![0.0; 10];
    // s = b − A x: rows 0..6 the PSD cone on svec(A) (off-diagonals × √2), row 6 Tr A = 1.
    let r2 = 2f64.sqrt();
    let scale = [1.0, r2, 1.0, r2, r2, 1.0];
    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    for (k, &sc) in scale.iter().enumerate() {
        ai.push(k);
        aj.push(k);
        av.push(-sc);
    }
    for &d in &[0usize, 2, 5] {
        ai.push(6);
        aj.push(d);
        av.push(1.0);
    }
    let a = CscMatrix::new_from_triplets(7, 10, ai, aj, av);
    let mut b = vec![0.0; 6];
    b.push(1.0);
    let cones = [
        SupportedConeT::PSDTriangleConeT(3),
        SupportedConeT::ZeroConeT(1),
    ];
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| Error::Settings(format!("the SDP solver could not be set up ({e:?})")))?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return Err(Error::Settings(format!(
            "the SDP of the ellipsoid fit did not solve: {:?}",
            solver.solution.status
        )));
    }
    let x = &solver.solution.x;
    let am = Matrix3::new(x[0], x[1], x[3], x[1], x[2], x[4], x[3], x[4], x[5]);
    let bv = Vector3::new(x[6], x[7], x[8]);
    let el = ellipsoid_from_quadric(&am, &bv, x[9]).ok_or_else(|| {
        Error::Settings("the SDP solution is on the boundary of the PSD cone: the samples do not cover the ellipsoid".into())
    })?;
    Ok(Ellipsoid {
        d: el.d * s,
        o: el.o * s + mu,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::calibration::fit_ellipsoid_ls;
    use crate::attitude::calibration::tests::{soft_iron, synthetic};

    #[test]
    fn sdp_and_least_squares_agree() {
        let (d, o) = soft_iron();
        for noise in [0.0, 1.0] {
            let ys = synthetic(&d, &o, 1500, noise);
            let ls = fit_ellipsoid_ls(&ys).unwrap();
            let sdp = fit_ellipsoid_sdp(&ys).unwrap();
            assert!(
                (ls.d - sdp.d).norm() < 1e-4 * d.norm(),
                "D: {}",
                ls.d - sdp.d
            );
            assert!((ls.o - sdp.o).norm() < 1e-3, "o: {}", ls.o - sdp.o);
            if noise == 0.0 {
                assert!((sdp.d - d).norm() < 1e-4 * d.norm());
                assert!((sdp.o - o).norm() < 1e-3);
            }
        }
    }
}
