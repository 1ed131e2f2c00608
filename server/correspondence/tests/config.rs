//! The configuration file: the shipped file equals the documented defaults; unknown keys and bad
//! values are errors that name the key.

use kinecorr_config::TomlConfig;
use kinecorr_correspondence::CorrespondenceConfig;

fn err(text: &str) -> String {
    CorrespondenceConfig::from_toml_str(text, "test.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn shipped_config_is_the_default() {
    let path =
        std::path::Path::new(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
            .join("../../configs/correspondence.toml");
    assert_eq!(
        CorrespondenceConfig::from_file(path).unwrap(),
        CorrespondenceConfig::default()
    );
}

#[test]
fn unknown_keys_and_bad_values_are_rejected() {
    assert!(
        err("[affinity]\nsigma = 1.0\n").contains("unknown field `sigma`"),
        "{}",
        err("[affinity]\nsigma = 1.0\n")
    );
    assert!(err("[solvr]\n").contains("unknown field `solvr`"));
    assert!(err("[distance]\nsmoothing = -0.1\n").contains("distance.smoothing = -0.1"));
    assert!(err("[distance]\nsmoothing = nan\n").contains("distance.smoothing = NaN"));
    assert!(err("[limbs]\narm_chain_slack = 0.0\n").contains("limbs.arm_chain_slack = 0"));
    assert!(err("[affinity]\nsigma_v = -1.0\n").contains("affinity.sigma_v = -1"));
    assert!(
        err("[affinity]\nsigma_e = 0.0\n")
            .contains("affinity.sigma_e = 0: expected a finite value > 0")
    );
    assert!(err("[affinity]\nsigma_v = \"wide\"\n").contains("invalid type"));
    assert!(err("[solver]\nstarts = [\"random\"]\n").contains("unknown variant `random`"));
    assert!(err("[solver]\nstarts = []\n").contains("solver.starts is empty"));
    assert!(err("[graph]\nfixed_joints = \"fold_some\"\n").contains("unknown variant `fold_some`"));
    // The keys of 2026-12-24, each refused by name.
    assert!(
        err("[graph]\nmin_attachment_fraction = -0.01\n")
            .contains("graph.min_attachment_fraction = -0.01")
    );
    assert!(
        err("[learner_graph]\nmin_end_fraction = nan\n")
            .contains("learner_graph.min_end_fraction = NaN")
    );
    assert!(err("[tree]\nfold_weight = -1.0\n").contains("tree.fold_weight = -1"));
    assert!(
        err("[distance]\ntranslation_weight = 0.0\nrotation_weight = 0.0\n").contains("both 0")
    );
}
