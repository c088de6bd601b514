//! The replay page's scene from a simulated run: its poses are our FK at the recorded
//! configurations, its first frame's points and ellipsoids are the run's initial
//! solution's, and the embedded JSON is held in a reviewed snapshot (its binary arrays
//! decoded and printed with 5 significant digits, so that f32 rounding cannot flip it).

use std::path::Path;

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use multipoint::Scenario;
use multipoint::kinematics::{Data, fk};
use serde_json::Value;

fn scenario(name: &str, duration: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("duration = 2.0"), "{name} runs 2 s");
    let text = text.replace("duration = 2.0", &format!("duration = {duration}"));
    Scenario::from_toml(&text, &path).unwrap()
}

fn f32s(s: &str) -> Vec<f32> {
    STANDARD
        .decode(s)
        .unwrap()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

/// The scene JSON with each base64 array of f32 replaced by its numbers (5 significant
/// digits, one line per record; |x| < 1e-9 printed as 0: f32 rounding of a computed
/// zero), and each mesh's u16/index arrays by their byte counts.
fn readable(v: &mut Value, key: &str) {
    match v {
        Value::Object(map) => {
            for (k, x) in map.iter_mut() {
                readable(x, k);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(|x| readable(x, key)),
        Value::String(s) => {
            // Each f32 array with its stride (0: one line), one line per record.
            let f32_keys = [
                ("time", 0),
                ("poses", 7),
                ("contact", 3),
                ("force", 3),
                ("frames", 18),
                ("arrows", 6),
                ("displacement", 0),
                ("target", 0),
            ];
            if let Some(&(_, stride)) = f32_keys.iter().find(|(k, _)| *k == key) {
                let numbers: Vec<String> = f32s(s)
                    .iter()
                    .map(|&x| {
                        let x = f64::from(x);
                        if x.is_nan() {
                            "NaN".to_owned()
                        } else if x.abs() < 1e-9 {
                            "0".to_owned()
                        } else {
                            format!("{x:.4e}")
                        }
                    })
                    .collect();
                let stride = if stride == 0 {
                    numbers.len().max(1)
                } else {
                    stride
                };
                *v = Value::Array(
                    numbers
                        .chunks(stride)
                        .map(|c| Value::String(c.join(" ")))
                        .collect(),
                );
            } else if ["positions", "indices", "offsets"].contains(&key) {
                *v = Value::String(format!("{} bytes", STANDARD.decode(&*s).unwrap().len()));
            }
        }
        Value::Number(n) => {
            if let Some(x) = n.as_f64().filter(|x| x.fract() != 0.0) {
                *v = Value::String(format!("{x:.4e}"));
            }
        }
        _ => {}
    }
}

/// The page's link poses are our FK at the kept samples' configurations (to f32
/// rounding: 6e-8 relative, 1e-6 absolute at the iiwa's 1.3 m reach).
#[test]
fn link_poses_are_fk_at_the_recorded_configurations() {
    let s = scenario("iiwa14_obstacle.toml", "0.2");
    let out = s.simulate(None, |_| {}).unwrap();
    let (scene, warnings) = s.replay_scene(&out, "iiwa14").unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let kept = multipoint::replay::run::subsample(&out.trace.time);
    assert_eq!(scene.frames.count, kept.len());
    // 0.2 s at <= 60 frames/s: 13 frames (t = 0, 1/60, ..., 0.2).
    assert!(kept.len() <= 13, "{}", kept.len());
    let poses = f32s(&scene.frames.poses);
    let n = scene.links.len();
    let mut data = Data::new(&s.chain);
    for (f, &k) in kept.iter().enumerate() {
        let p = fk(&s.chain, &mut data, out.trace.q[k].as_slice()).unwrap();
        for (i, link) in scene.links.iter().enumerate() {
            let id = s.chain.link_id(&link.name).unwrap();
            let t = p.link(id).translation.vector;
            let got = &poses[(f * n + i) * 7..(f * n + i) * 7 + 3];
            for a in 0..3 {
                assert!(
                    (f64::from(got[a]) - t[a]).abs() < 1e-6,
                    "frame {f} {}",
                    link.name
                );
            }
        }
    }
    // Every link of the chain is drawn, with the iiwa's visual meshes.
    let mut drawn: Vec<_> = s.chain.carried_links().to_vec();
    drawn.push(s.chain.base());
    drawn.sort_by_key(|l| l.0);
    drawn.dedup();
    assert_eq!(n, drawn.len());
    assert!(scene.links.iter().filter(|l| !l.visual.is_empty()).count() >= 8);
}

/// The page's geometry built apart (as `simulate` does, beside the run) gives the page
/// built in one go, to the byte; a geometry of another chain, or of the same obstacle
/// moved by 1 mm, is refused, not drawn with the wrong links or in the wrong place.
#[test]
fn geometry_built_apart_gives_the_same_page() {
    let s = scenario("iiwa14_obstacle.toml", "0.1");
    let out = s.simulate(None, |_| {}).unwrap();
    let (whole, _) = s.replay_scene(&out, "t").unwrap();
    let geometry = s.replay_geometry().unwrap();
    let (apart, _) = s.replay_scene_with(geometry, &out, "t").unwrap();
    assert_eq!(
        multipoint::replay::scene_json(&whole).unwrap(),
        multipoint::replay::scene_json(&apart).unwrap()
    );
    let mismatch = |e: multipoint::Error| {
        assert!(format!("{e:?}").contains("Mismatch"), "{e}");
    };
    let other = scenario("planar8_obstacle.toml", "0.1");
    mismatch(
        s.replay_scene_with(other.replay_geometry().unwrap(), &out, "t")
            .unwrap_err(),
    );
    let mut moved = s.obstacle_list().unwrap();
    assert!(!moved.is_empty(), "the scenario has its post");
    moved[0].xyz.x += 1e-3;
    let geometry = multipoint::replay::run::Geometry::new(&s.robot, &s.chain, &moved).unwrap();
    mismatch(s.replay_scene_with(geometry, &out, "t").unwrap_err());
}

/// The first frame's chosen points are the run's initial points, and their `C_true`
/// ellipsoids are `F` times the eigenvalues of the initial solution's blocks: their
/// semi-axes sum to `F tr(C_t)` (to f32 rounding).
#[test]
fn first_frame_points_and_ellipsoids_are_the_initial_solutions() {
    let s = scenario("planar8_two_point.toml", "0.1");
    let out = s.simulate(None, |_| {}).unwrap();
    let (scene, _) = s.replay_scene(&out, "two point").unwrap();
    let names: Vec<&str> = scene.points.iter().map(|p| p.name.as_str()).collect();
    let expected: Vec<&str> = out.points.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, expected);
    let c = out.initial.evaluation.true_compliance.as_ref().unwrap();
    let blocks = out.row_blocks();
    let force = scene.scales.ellipsoid_force;
    for (i, p) in scene.points.iter().enumerate() {
        let row = &f32s(&p.frames)[..18];
        assert_eq!(row[0], 1.0, "{} present at frame 0", p.name);
        // Planar: rows x, y (translational), rz.
        let b = blocks[i].start;
        let trace = c[(b, b)] + c[(b + 1, b + 1)];
        let sum: f64 = row[8..11].iter().map(|&x| f64::from(x)).sum();
        assert!(
            (sum - force * trace).abs() <= 1e-6 * force * trace,
            "{}: {sum} vs {}",
            p.name,
            force * trace
        );
    }
    // The panel's last target is C* f, f the forces at the point that have started.
    let t_end = *out.trace.time.last().unwrap();
    for (p, point) in scene.panel.iter().zip(&out.points) {
        let rows: Vec<usize> = point.frame.rows.iter().collect();
        let mut f = nalgebra::DVector::zeros(rows.len());
        for (at, value, start) in &out.forces {
            if *at == point.name && *start <= t_end {
                for (j, &r) in rows.iter().enumerate() {
                    f[j] += value[r];
                }
            }
        }
        let want = point.target.compliance() * f;
        let got = f32s(&p.target);
        let last = &got[got.len() - rows.len()..];
        for j in 0..rows.len() {
            // f32 rounding of a value of |C* f| <= 0.05 m.
            assert!(
                (f64::from(last[j]) - want[j]).abs() < 1e-8,
                "{} row {j}",
                p.name
            );
        }
    }
}

#[test]
fn scene_json_snapshot() {
    let s = scenario("planar8_obstacle.toml", "0.2");
    let out = s.simulate(None, |_| {}).unwrap();
    let (scene, _) = s.replay_scene(&out, "planar8_obstacle (paper)").unwrap();
    let mut json: Value =
        serde_json::from_str(&multipoint::replay::scene_json(&scene).unwrap()).unwrap();
    readable(&mut json, "");
    insta::assert_snapshot!(serde_json::to_string_pretty(&json).unwrap());
}
