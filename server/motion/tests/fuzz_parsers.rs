//! The file parsers under hostile input: real files (our H1 URDF, our BVH fixtures, the DeepMimic
//! walk) mutated at random (truncated, bytes changed, lines deleted or repeated, numbers replaced
//! by extremes, NaN and infinities), a bounded number of seeded cases per format. Every case
//! ends in a model or motion that passes its own checks or in an error naming the file, never in
//! a panic, a non-finite value or a hang.

use kinecorr_config::TomlConfig;
use std::path::PathBuf;

use kinecorr_correspondence::KinematicModel;
use kinecorr_correspondence::synthetic::fuzz_parser;
use kinecorr_motion::deepmimic::{self, parse_deepmimic};
use kinecorr_motion::{BvhOptions, parse_bvh};
use rand::SeedableRng;
use rand_pcg::Pcg64;

const CASES: usize = 1000;

fn root() -> PathBuf {
    PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
}

#[test]
fn the_urdf_parser_refuses_or_builds_a_valid_model_for_every_mutation() {
    let text = std::fs::read_to_string(root().join("configs/robots/h1.urdf")).unwrap();
    let refused = fuzz_parser(
        "h1.urdf",
        &text,
        &mut Pcg64::seed_from_u64(1),
        CASES,
        |t| KinematicModel::from_urdf_str(t, "h1.urdf (mutated)").map_err(|e| e.to_string()),
        |m: &KinematicModel| {
            assert!(m.links().iter().all(|l| l.mass.is_finite()));
            assert!(
                m.joints().iter().all(|j| j
                    .origin
                    .translation
                    .vector
                    .iter()
                    .all(|v| v.is_finite()))
            );
        },
    );
    assert!(
        refused > CASES / 10,
        "mutations are refused ({refused} of {CASES})"
    );
}

#[test]
fn the_bvh_parser_refuses_or_builds_a_valid_motion_for_every_mutation() {
    for (k, file) in ["cmu_style.bvh", "sfu_style.bvh"].iter().enumerate() {
        let text =
            std::fs::read_to_string(root().join("bench/semantic/fixtures").join(file)).unwrap();
        let refused = fuzz_parser(
            file,
            &text,
            &mut Pcg64::seed_from_u64(10 + k as u64),
            CASES,
            |t| parse_bvh(t, file, &BvhOptions::default()).map_err(|e| e.to_string()),
            |m| {
                m.validate()
                    .expect("a motion the parser returns passes its checks")
            },
        );
        assert!(
            refused > CASES / 10,
            "{file}: mutations are refused ({refused} of {CASES})"
        );
    }
}

#[test]
fn the_deepmimic_parser_refuses_or_builds_a_valid_motion_for_every_mutation() {
    let dir = PathBuf::from(
        std::env::var("KINECORR_MOTION_DIR")
            .expect("KINECORR_MOTION_DIR is not set: run scripts/test.sh"),
    );
    let text = std::fs::read_to_string(dir.join("humanoid3d_walk.txt")).unwrap();
    let skeleton = KinematicModel::from_urdf_file(dir.join("humanoid.urdf"))
        .unwrap()
        .scaled(deepmimic::HUMANOID_SCALE);
    let refused = fuzz_parser(
        "humanoid3d_walk.txt",
        &text,
        &mut Pcg64::seed_from_u64(20),
        CASES,
        |t| parse_deepmimic(t, "walk (mutated)", skeleton.clone()).map_err(|e| e.to_string()),
        |m| {
            m.validate()
                .expect("a motion the parser returns passes its checks")
        },
    );
    assert!(
        refused > CASES / 20,
        "mutations are refused ({refused} of {CASES})"
    );
}

#[test]
fn the_config_parsers_refuse_or_accept_every_mutation_without_panicking() {
    let correspondence =
        std::fs::read_to_string(root().join("configs/correspondence.toml")).unwrap();
    fuzz_parser(
        "correspondence.toml",
        &correspondence,
        &mut Pcg64::seed_from_u64(30),
        CASES,
        |t| {
            kinecorr_correspondence::CorrespondenceConfig::from_toml_str(t, "mutated")
                .map_err(|e| e.to_string())
        },
        |_| {},
    );
    let retarget = std::fs::read_to_string(root().join("configs/retarget.toml")).unwrap();
    fuzz_parser(
        "retarget.toml",
        &retarget,
        &mut Pcg64::seed_from_u64(31),
        CASES,
        |t| {
            kinecorr_motion::RetargetingConfig::from_toml_str(t, "mutated")
                .map_err(|e| e.to_string())
        },
        |_| {},
    );
}
