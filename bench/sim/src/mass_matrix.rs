//! `bench-mass-matrix`: what a sparse multibody mass-matrix assembly would gain over rapier 0.36's
//! dense one, on H1's tree, timed with the same arithmetic (nalgebra `quadform`, f32, as in
//! `Multibody::update_mass_matrix`): for each of the 20 bodies, M += J^T M_body J with a dense 6 x 25
//! Jacobian, against the same product restricted to the dofs the body actually depends on (the
//! floating base's 6 and its ancestors' joints). Prints one JSON object. For an upstream proposal;
//! nothing here is used by the simulation.

use std::path::PathBuf;
use std::time::Instant;

use kinecorr_correspondence::KinematicModel;
use nalgebra::{DMatrix, Matrix6};

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = KinematicModel::from_urdf_file(root.join("configs/robots/h1.urdf")).expect("h1");
    let ndofs = 6 + model.nq();
    // Dofs each link depends on: the base's 6 and every moving joint on its path to the root.
    let links = model.links().len();
    let mut dofs: Vec<Vec<usize>> = vec![(0..6).collect(); links];
    for j in model.joints() {
        let mut d = dofs[j.parent].clone();
        if j.kind.dof() == 1 {
            d.push(6 + j.q_offset);
        }
        dofs[j.child] = d;
    }
    // The simulated bodies: links with mass (massless frames such as H1's IMU are not simulated).
    let bodies: Vec<&Vec<usize>> = dofs
        .iter()
        .zip(model.links())
        .filter(|(_, l)| l.mass > 0.0)
        .map(|(d, _)| d)
        .collect();
    let mass = Matrix6::<f32>::identity() * 2.0;
    let mass_d = DMatrix::<f32>::from_fn(6, 6, |i, j| mass[(i, j)]);
    let jac: Vec<DMatrix<f32>> = bodies
        .iter()
        .enumerate()
        .map(|(b, d)| {
            let mut jm = DMatrix::<f32>::zeros(6, ndofs);
            for (k, &c) in d.iter().enumerate() {
                for r in 0..6 {
                    jm[(r, c)] = ((b * 31 + k * 7 + r) % 13) as f32 * 0.1 + 0.05;
                }
            }
            jm
        })
        .collect();
    let jac_sparse: Vec<DMatrix<f32>> = bodies
        .iter()
        .zip(&jac)
        .map(|(d, jm)| DMatrix::<f32>::from_fn(6, d.len(), |r, k| jm[(r, d[k])]))
        .collect();
    let reps = 20_000;
    let mut dense = DMatrix::<f32>::zeros(ndofs, ndofs);
    let t0 = Instant::now();
    for _ in 0..reps {
        dense.fill(0.0);
        for jm in &jac {
            dense.quadform(1.0, &mass_d, jm, 1.0);
        }
        std::hint::black_box(&dense);
    }
    let dense_us = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
    let mut sparse = DMatrix::<f32>::zeros(ndofs, ndofs);
    let mut blocks: Vec<DMatrix<f32>> = bodies
        .iter()
        .map(|d| DMatrix::zeros(d.len(), d.len()))
        .collect();
    let t0 = Instant::now();
    for _ in 0..reps {
        sparse.fill(0.0);
        for ((d, jm), block) in bodies.iter().zip(&jac_sparse).zip(&mut blocks) {
            block.fill(0.0);
            block.quadform(1.0, &mass_d, jm, 1.0);
            for (a, &ra) in d.iter().enumerate() {
                for (b, &rb) in d.iter().enumerate() {
                    sparse[(ra, rb)] += block[(a, b)];
                }
            }
        }
        std::hint::black_box(&sparse);
    }
    let sparse_us = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
    let err = (&dense - &sparse).abs().max();
    let mean_cols = bodies.iter().map(|d| d.len()).sum::<usize>() as f64 / bodies.len() as f64;
    println!(
        "{}",
        serde_json::json!({
            "bodies": bodies.len(), "dofs": ndofs, "mean_nonzero_jacobian_columns": mean_cols,
            "dense_quadforms_us": dense_us, "sparse_quadforms_us": sparse_us, "speedup": dense_us / sparse_us,
            "max_abs_difference": err,
        })
    );
}
