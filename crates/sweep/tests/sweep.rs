//! The sweep against the facade it drives: a sample is the scenario's variant solved or
//! simulated on its own, whatever thread or chunk ran it.

use std::path::PathBuf;

use multipoint::Scenario;
use sweep::{Grid, Options, Space, Sweep, Table, variant};

fn scenario(name: &str) -> (Scenario, String) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/scenarios")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    (Scenario::from_toml(&text, &path).unwrap(), text)
}

/// Every cell of a table as text (numbers in their round-trip form, so equal text is
/// equal bits).
fn cells(t: &Table) -> Vec<Vec<String>> {
    (0..t.rows())
        .map(|r| (0..t.columns.len()).map(|c| t.csv_cell(c, r)).collect())
        .collect()
}

#[test]
fn a_sample_is_its_variant_solved_alone() {
    // The post moves, the object stiffens and the shoulder turns: the sweep's fast path
    // (one ControlData, obstacle poses set, object rebuilt in the model) must give what
    // loading the variant file and solving it gives. Both run the same floating-point
    // operations on the same inputs, so they agree exactly.
    let (s, text) = scenario("iiwa14_obstacle.toml");
    let space = Space::of(&s);
    let grid = Grid::parse(
        "iiwa_joint_1=-0.4,0.3 obstacle.post.y=-0.06,0,0.04 object_scale=0.5,3",
        &space,
    )
    .unwrap();
    let sweep = Sweep::new(&s, &text, grid.clone(), Options::default()).unwrap();
    let records = sweep.run(&|_| {});
    assert_eq!(records.len(), 12);
    let mut chosen = 0;
    for r in &records {
        let v = variant::scenario(&s, &text, &space, &r.sample, None).unwrap();
        let report = v.solve(None).unwrap();
        let (solution, e) = (&report.solution, &report.solution.evaluation);
        let m = r.metrics.as_ref().expect("every sample solves");
        assert_eq!(v.q, r.sample.q);
        assert_eq!(m.rank, solution.rank);
        assert_eq!(m.realizable, solution.realizable);
        assert_eq!(m.bounded, e.bounded);
        assert_eq!(m.stable, e.stable);
        assert_eq!(
            m.compliance_error, e.compliance_error,
            "sample {}",
            r.sample.index
        );
        assert_eq!(m.chosen.len(), report.chosen_points.len());
        for (a, b) in m.chosen.iter().zip(&report.chosen_points) {
            assert_eq!(
                (&a.obstacle, &a.link, a.distance),
                (&b.obstacle, &b.link, b.distance)
            );
        }
        chosen += m.chosen.len();
    }
    // The grid is near enough the post that some samples choose a point and some don't.
    assert!(
        chosen > 0 && chosen < records.len(),
        "{chosen} points chosen"
    );
}

#[test]
fn results_do_not_depend_on_threads_or_chunks() {
    // The selection's hysteresis and the obstacle poses are reset per sample, so a sample
    // after another one (on the same worker) comes out as it would alone.
    let (s, text) = scenario("iiwa14_obstacle.toml");
    let space = Space::of(&s);
    let spec =
        "iiwa_joint_2=0.2:1.0:5 obstacle.post.x=-0.05~0.05 object_scale=0.5~2 samples=4 seed=11";
    let grid = Grid::parse(spec, &space).unwrap();
    let one = Options {
        threads: Some(1),
        ..Options::default()
    };
    let two = Options {
        threads: Some(2),
        ..Options::default()
    };
    let a = Sweep::new(&s, &text, grid.clone(), one).unwrap();
    let b = Sweep::new(&s, &text, grid, two).unwrap();
    let serial = a.run(&|_| {});
    let parallel = b.run(&|_| {});
    // In reverse chunks of 3, each on a fresh worker.
    let mut chunks = Vec::new();
    let n = b.len();
    for start in (0..n).step_by(3).rev() {
        chunks.push(b.run_range(start..(start + 3).min(n), &|_| {}));
    }
    let chunked: Vec<_> = chunks.into_iter().rev().flatten().collect();
    let t = |r: &[sweep::Record], s: &Sweep<'_>| cells(&Table::new(s, r));
    assert_eq!(t(&serial, &a), t(&parallel, &b));
    assert_eq!(t(&serial, &a), t(&chunked, &b));
    // One worker, samples in a scrambled order: the same records.
    let mut w = b.worker();
    for i in [7, 0, 19, 3, 3, 12] {
        assert_eq!(b.run_one(i, &mut w), serial[i]);
    }
}

#[test]
fn failures_are_reported_per_sample() {
    // planar3_overdetermined targets more rows than joints: no sample is realizable, and
    // each says so with its rank.
    let (s, text) = scenario("planar3_overdetermined.toml");
    let space = Space::of(&s);
    let joint = &space.joints[0];
    let grid = Grid::parse(&format!("{joint}=0:1:3"), &space).unwrap();
    let sweep = Sweep::new(&s, &text, grid, Options::default()).unwrap();
    for r in sweep.run(&|_| {}) {
        let m = r.metrics.as_ref().unwrap();
        assert!(!m.realizable);
        assert_eq!(
            r.failure.as_deref(),
            Some(format!("not realizable: rank {} of {} target rows", m.rank, m.rows).as_str())
        );
        assert!(m.rank < m.rows);
    }
    // force_scale needs --simulate, which needs [simulation].
    let grid = Grid::parse("force_scale=1,2", &space).unwrap();
    let e = Sweep::new(&s, &text, grid, Options::default()).unwrap_err();
    assert!(e.to_string().contains("--simulate"), "{e}");
}

#[test]
fn the_smallest_eigenvalue_decides_stability() {
    // `stable` is the solver's test on sym(K_theta); the reported smallest eigenvalue
    // must agree in sign: >= -1e-9 |lambda|_max (the default rank tolerance) exactly when
    // stable. Checked over a sweep of the free-end scenario, whose K_j can be indefinite.
    let (s, text) = scenario("planar8_free_end.toml");
    let space = Space::of(&s);
    let grid = Grid::parse("joint2=-1.2:1.2:7 joint5=-1.2:1.2:7", &space).unwrap();
    for method in multipoint::solver::Method::ALL {
        let options = Options {
            method: Some(method),
            ..Options::default()
        };
        let sweep = Sweep::new(&s, &text, grid.clone(), options).unwrap();
        for r in sweep.run(&|_| {}) {
            let m = r.metrics.as_ref().unwrap();
            assert!(m.min_eigenvalue.is_finite());
            if m.stable {
                // Positive semidefinite up to the rank tolerance (1e-9 relative) times the
                // largest eigenvalue, which is at most the stiffness' Frobenius norm.
                assert!(m.min_eigenvalue > -1e-6, "{method:?}: {}", m.min_eigenvalue);
            } else {
                assert!(m.min_eigenvalue < 0.0, "{method:?}: {}", m.min_eigenvalue);
            }
        }
    }
}

#[test]
fn a_simulated_sample_is_its_variant_simulated() {
    // The scenario's own sample (no axis moves it) must run as `simulate` of the file;
    // a moved obstacle, as `simulate` of the moved file.
    let (s, text) = scenario("planar8_obstacle.toml");
    let space = Space::of(&s);
    let grid = Grid::parse("obstacle.pillar.y=0,0.035 force_scale=1", &space).unwrap();
    let options = Options {
        simulate: true,
        duration: Some(0.3),
        ..Options::default()
    };
    let sweep = Sweep::new(&s, &text, grid, options).unwrap();
    let records = sweep.run(&|_| {});
    for r in &records {
        let v = variant::scenario(&s, &text, &space, &r.sample, Some(0.3)).unwrap();
        let outcome = v.simulate_with(None, 1.0, None, |_| {}).unwrap();
        let sim = r.simulation.as_ref().unwrap();
        assert_eq!(sim.settled, outcome.summary.settled);
        assert_eq!(sim.peak_contact_force, outcome.summary.peak_contact_force);
        assert!(sim.displacement_error.is_some_and(f64::is_finite));
    }
    // The pillar's edge is 4 cm below link 4 and the 10 N toward it moves the point
    // about C* f = 0.001 m/N x 10 N = 1 cm: no contact. Moved 3.5 cm up, the gap is 5 mm
    // and the link meets it.
    let force = |i: usize| {
        records[i]
            .simulation
            .as_ref()
            .unwrap()
            .peak_contact_force
            .unwrap()
    };
    assert_eq!(force(0), 0.0);
    assert!(force(1) > 0.0, "{}", force(1));
}
