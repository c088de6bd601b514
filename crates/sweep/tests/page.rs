//! The sweep's 3D page (`sweep.html`): where each sample's point is drawn and in what
//! colour, against forward kinematics and the sweep's own table.

use std::path::PathBuf;

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use multipoint::Scenario;
use multipoint::kinematics::{Data, fk};
use multipoint::replay::colormap::{NO_VALUE, VIRIDIS};
use sweep::{Column, Grid, Options, Space, Sweep, Table, heatmap, page};

fn scenario(name: &str) -> (Scenario, String) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/scenarios")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    (Scenario::from_toml(&text, &path).unwrap(), text)
}

fn f32s(b64: &str) -> Vec<f32> {
    STANDARD
        .decode(b64)
        .unwrap()
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn rgb(b64: &str) -> Vec<[u8; 3]> {
    STANDARD
        .decode(b64)
        .unwrap()
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}

#[test]
fn the_page_draws_each_sample_where_its_point_is_in_its_metric_colour() {
    let (s, text) = scenario("iiwa14_obstacle.toml");
    let space = Space::of(&s);
    let grid = Grid::parse(
        "iiwa_joint_1=-1:1:6 iiwa_joint_2=-0.3:1.4:5 object_scale=0.5,2",
        &space,
    )
    .unwrap();
    let sweep = Sweep::new(&s, &text, grid, Options::default()).unwrap();
    let mut records = sweep.run(&|_| {});
    // Two samples lost (as a cluster chunk can be): no metric, drawn grey.
    let lost = sweep.lost(7..9, "chunk 7..9 lost: test");
    records.splice(7..9, lost);
    let table = Table::new(&sweep, &records);
    let scene = page::scene(&sweep, &records, &table, "iiwa14", None).unwrap();
    let cloud = scene.cloud.as_ref().expect("a sweep's page has its cloud");
    let n = records.len();
    assert_eq!((cloud.samples, cloud.shown, cloud.stride), (n, n, 1));
    assert_eq!(scene.obstacles.len(), 1, "the post");
    assert!(!scene.links.is_empty());

    // Positions: the contact point (iiwa14_obstacle targets no explicit point) at each
    // sample's configuration, as f32: within 2^-24 relative of |p| <= 1.5 m, so 1e-7 m.
    let names: Vec<&str> = cloud.tracks.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["contact"]);
    let positions = f32s(&cloud.tracks[0].positions);
    assert_eq!(positions.len(), 3 * n);
    let mut data = Data::new(&s.chain);
    let contact = s.model.contact().frame.point;
    for (i, r) in records.iter().enumerate() {
        let p = fk(&s.chain, &mut data, &r.sample.q)
            .unwrap()
            .point(&contact);
        for k in 0..3 {
            let drawn = f64::from(positions[3 * i + k]);
            assert!(
                (drawn - p[k]).abs() <= 1e-7,
                "sample {i} axis {k}: {drawn} vs {}",
                p[k]
            );
        }
    }
    // The samples do spread: the grid turns the shoulder by 2 rad.
    let xs: Vec<f32> = positions.iter().step_by(3).copied().collect();
    let spread =
        xs.iter().fold(f32::MIN, |a, &b| a.max(b)) - xs.iter().fold(f32::MAX, |a, &b| a.min(b));
    assert!(spread > 0.1, "x spread {spread} m");

    // The metrics are the heatmaps', compliance_error first shown.
    let metrics: Vec<&str> = cloud.metrics.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(metrics, heatmap::metrics(false));
    assert_eq!(metrics[cloud.selected], page::DEFAULT_METRIC);
    for m in &cloud.metrics {
        let colours = rgb(&m.colors);
        assert_eq!(colours.len(), n, "{}", m.name);
        // The lost samples have no value.
        assert_eq!(colours[7..9], [NO_VALUE, NO_VALUE], "{}", m.name);
        match table.column(&m.name).unwrap() {
            Column::Bool(v) => {
                assert!(m.flag);
                for (i, (c, b)) in colours.iter().zip(v).enumerate() {
                    if !(7..9).contains(&i) {
                        assert_eq!(
                            *c,
                            if *b { VIRIDIS[8] } else { VIRIDIS[0] },
                            "{} {i}",
                            m.name
                        );
                    }
                }
            }
            Column::Float(v) => {
                assert!(!m.flag);
                // The range is the finite values' and its ends get the map's ends.
                let finite: Vec<(usize, f64)> = v
                    .iter()
                    .copied()
                    .enumerate()
                    .filter(|(_, x)| x.is_finite())
                    .collect();
                assert_eq!(m.missing, n - finite.len(), "{}", m.name);
                let (lo, hi) = finite
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(_, x)| {
                        (a.min(x), b.max(x))
                    });
                assert_eq!(m.range, Some([lo, hi]), "{}", m.name);
                assert!(hi > lo, "{}: the grid gives different values", m.name);
                // Viridis' green channel rises from stop to stop (1, 44, ..., 231): a
                // larger value never has less green, the ends are the map's ends.
                let mut sorted = finite.clone();
                sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
                for w in sorted.windows(2) {
                    assert!(
                        colours[w[0].0][1] <= colours[w[1].0][1],
                        "{}: {w:?}",
                        m.name
                    );
                }
                assert_eq!(colours[sorted[0].0], VIRIDIS[0], "{}", m.name);
                assert_eq!(
                    colours[sorted[sorted.len() - 1].0],
                    VIRIDIS[8],
                    "{}",
                    m.name
                );
                for (i, x) in v.iter().enumerate() {
                    if !x.is_finite() {
                        assert_eq!(colours[i], NO_VALUE, "{} {i}", m.name);
                    }
                }
            }
            other => panic!("{}: {other:?}", m.name),
        }
    }

    // Another metric first, and one the page does not have.
    let scene = page::scene(&sweep, &records, &table, "t", Some("min_eigenvalue")).unwrap();
    let c = scene.cloud.unwrap();
    assert_eq!(c.metrics[c.selected].name, "min_eigenvalue");
    let e = page::scene(&sweep, &records, &table, "t", Some("rank")).unwrap_err();
    assert!(
        e.to_string().contains("'rank'") && e.to_string().contains("compliance_error"),
        "{e}"
    );

    // The page: one file, its JSON carries the cloud, no network.
    let first = page::scene(&sweep, &records, &table, "iiwa14", None).unwrap();
    let html = multipoint::replay::html(&first).unwrap();
    assert!(html.contains("\"cloud\":{\"samples\":60"));
    assert!(!html.contains("src=\"http"));
}

#[test]
fn a_planar_sweep_draws_every_sample_in_the_plane() {
    // A planar chain's points stay in its plane (z of the scenario's own configuration,
    // to f32 rounding: 1e-7 m), whatever the joints.
    let (s, text) = scenario("planar8_obstacle.toml");
    let space = Space::of(&s);
    let grid = Grid::parse("joint1=0.6:1.5:4 joint2=-0.8:0.1:4", &space).unwrap();
    let sweep = Sweep::new(&s, &text, grid, Options::default()).unwrap();
    let records = sweep.run(&|_| {});
    let table = Table::new(&sweep, &records);
    let scene = page::scene(&sweep, &records, &table, "planar8", None).unwrap();
    assert_eq!(scene.space, "planar");
    let cloud = scene.cloud.unwrap();
    let mut data = Data::new(&s.chain);
    let z = fk(&s.chain, &mut data, &s.q)
        .unwrap()
        .point(&s.model.contact().frame.point)
        .z;
    for t in &cloud.tracks {
        let p = f32s(&t.positions);
        assert_eq!(p.len(), 3 * 16);
        assert!(
            p.iter()
                .skip(2)
                .step_by(3)
                .all(|pz| (f64::from(*pz) - z).abs() <= 1e-7),
            "{}",
            t.name
        );
    }
}
