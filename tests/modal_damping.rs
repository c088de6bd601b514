//! `[simulation] damping = "modal"` on an arm whose URDF guesses joint friction
//! (`<dynamics damping="0.5"/>` on every joint, as pybullet's iiwa has): the controller's
//! `B_j` is positive semidefinite and gives every mode its damping ratio by itself, so the
//! loop is damped on a robot without that friction (MuJoCo without joint damping, a real
//! arm whose friction the URDF overestimates). Before, `B_j` was the modal rule less the
//! URDF damping: indefinite (smallest eigenvalue -0.25 to -0.31 N m s/rad on pybullet's
//! iiwa), and the loop grew without that damping.

use multipoint::Scenario;
use multipoint::solver::Method;

/// The damping pybullet's iiwa URDF puts on every joint [N m s/rad].
const URDF_DAMPING: f64 = 0.5;

fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The shipped elbow scenario on `urdf` (text), written beside it in a temporary directory.
fn elbow_on(urdf: &str, dir: &std::path::Path) -> Scenario {
    std::fs::write(dir.join("iiwa14.urdf"), urdf).unwrap();
    let text = std::fs::read_to_string(repo("robots/scenarios/iiwa14_elbow.toml")).unwrap();
    let text = text.replace("urdf = \"../iiwa14.urdf\"", "urdf = \"iiwa14.urdf\"");
    Scenario::from_toml(&text, &dir.join("elbow.toml")).unwrap()
}

#[test]
fn modal_damping_is_positive_semidefinite_and_does_not_count_on_urdf_friction() {
    let shipped = std::fs::read_to_string(repo("robots/iiwa14.urdf")).unwrap();
    let damped = shipped.replace(
        "type=\"revolute\">",
        &format!("type=\"revolute\">\n    <dynamics damping=\"{URDF_DAMPING}\"/>"),
    );
    assert_eq!(damped.matches("<dynamics").count(), 7, "one per joint");
    let root = std::env::temp_dir().join(format!("multipoint-modal-{}", std::process::id()));
    let (dir, plain_dir) = (root.join("damped"), root.join("plain"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(&plain_dir).unwrap();
    let with = elbow_on(&damped, &dir);
    assert!(
        with.chain
            .variables()
            .iter()
            .all(|v| v.damping == URDF_DAMPING),
        "the URDF damping is loaded"
    );
    let without = elbow_on(&shipped, &plain_dir);
    for method in Method::ALL {
        let model = with.model_for(Some(method));
        let b = model.damping().clone();
        let scale = b.amax();
        // PSD by construction (`M Φ diag(d >= 0) Φ^T M`): the round-off of that congruence
        // is a few ulps of its largest entry, far below the -0.25 N m s/rad of the old rule.
        let smallest = b.clone().symmetric_eigenvalues().min();
        assert!(
            smallest >= -1e-12 * scale,
            "{method}: B_j has eigenvalue {smallest:.3e} N m s/rad"
        );
        // The rule does not read the URDF damping: the same B_j on the arm without it (the
        // same inertias, so the same modes), to round-off.
        let other = without.model_for(Some(method)).damping().clone();
        let gap = (&b - &other).amax();
        assert!(
            gap <= 1e-12 * scale,
            "{method}: B_j moves by {gap:.3e} with the URDF damping"
        );
        // B_j alone damps every mode: the linearised loop without any URDF damping,
        // M q'' + B_j q' + K_theta q = 0, has no growing mode, and its slowest decays in
        // 1 / (ζ ω_min) (ζ = 0.7, the modal rule's promise; 1e-9 relative, the decay's
        // eigenvalue round-off).
        let q = with.q.clone();
        let lin = multipoint::control::linearise(&model, &q).unwrap();
        let decay = multipoint::modes::decay(&lin.mass, &b, &lin.stiffness).unwrap();
        assert_eq!(
            decay.unstable, 0,
            "{method}: a mode grows without URDF damping"
        );
        let modes = multipoint::modes::modes(&lin.mass, &lin.stiffness).unwrap();
        if let Some(w) = modes.lowest_stiff_frequency() {
            let expected = 1.0 / (0.7 * w);
            let slowest = decay.slowest.unwrap();
            assert!(
                (slowest - expected).abs() <= 1e-9 * expected,
                "{method}: slowest {slowest:.6} s, expected {expected:.6} s"
            );
        }
    }
    std::fs::remove_dir_all(&root).unwrap();
}
