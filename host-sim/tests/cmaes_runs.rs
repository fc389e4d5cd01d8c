//! `--learner cma-es`: a `reprise learn` run killed with SIGKILL after an iteration's checkpoint
//! and resumed equals the uninterrupted run byte for byte; its checkpoint holds the CMA-ES state
//! and its skill names the learner; a REPS checkpoint is not continued as CMA-ES (nor the other
//! way); a tiny sweep with CMA-ES records the learner in its plan and fingerprints.
#![allow(clippy::unwrap_used)]

mod common;

use common::{TINY_SWEEP, fails_with, learn_a3, ok, s};

const SHORT: [&str; 6] = ["--iterations", "6", "--samples", "8", "--seed", "4"];

fn cma() -> Vec<&'static str> {
    let mut a = SHORT.to_vec();
    a.extend(["--learner", "cma-es"]);
    a
}

#[test]
fn a_killed_cmaes_run_resumes_bit_identical() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let (whole, killed) = (dir.path().join("whole"), dir.path().join("killed"));
    let args = cma();
    ok(&learn_a3(s(&whole), &args));
    let ck = std::fs::read_to_string(whole.join("checkpoint.json")).unwrap();
    assert!(
        ck.contains("\"cmaes\":{\"sigma\":"),
        "the checkpoint holds the CMA-ES state"
    );
    assert!(
        ck.contains(r#"\"learner\":\"cma-es\""#),
        "the fingerprint names the learner"
    );
    let skill = std::fs::read_to_string(whole.join("skill.json")).unwrap();
    assert!(skill.contains("\"learner\": \"cma-es\""), "{skill}");

    let mut child = common::paused_after(&learn_a3(s(&killed), &args), 3);
    child.kill().unwrap();
    assert_eq!(child.wait().unwrap().signal(), Some(9));
    ok(&learn_a3(s(&killed), &args));
    for f in ["checkpoint.json", "curve.csv", "skill.json"] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(killed.join(f)).unwrap(),
            "{f} differs between the uninterrupted and the resumed run"
        );
    }
    // the same folder with REPS is another run: refused, not continued
    fails_with(
        &learn_a3(s(&whole), &SHORT),
        "belongs to a run with other arguments",
    );
    // and a REPS run's files never mention CMA-ES
    let reps = dir.path().join("reps");
    ok(&learn_a3(s(&reps), &SHORT));
    let ck = std::fs::read_to_string(reps.join("checkpoint.json")).unwrap();
    assert!(!ck.contains("cmaes") && !ck.contains("learner"), "{ck}");
}

#[test]
fn a_cmaes_sweep_names_its_learner() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let mut args = TINY_SWEEP.to_vec();
    args.extend(["--learner", "cma-es", "--out", s(&out)]);
    let (said, _) = ok(&args);
    assert!(said.contains("learning with cma-es"), "{said}");
    let plan = std::fs::read_to_string(out.join("sweep.json")).unwrap();
    assert!(plan.contains("\"learner\": \"cma-es\""), "{plan}");
    let mut bad = TINY_SWEEP.to_vec();
    bad.extend(["--learner", "sgd", "--dry-run"]);
    fails_with(&bad, "unknown learner");
}
