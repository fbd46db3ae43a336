//! The real data sets, for the tests and benchmarks of every crate (included with
//! `#[path = ".../tests/support/data.rs"] mod data;`, so that each package reads them one way).
// Each includer uses a part.
#![allow(dead_code)]

use nalgebra::Vector2;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The repository's root, from the including package's manifest directory (the workspace
/// root or `crates/NAME`).
fn repository() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    if here.join("tests/data").is_dir() {
        here
    } else {
        here.join("../..")
    }
}

/// Where a real data set lives: the repository's copy (`tests/data/NAME`, where its licence
/// allows one), else `$POSEKIT_DATA/NAME` or `../shared/data/NAME` beside the repository.
pub fn dataset_path(name: &str) -> PathBuf {
    let vendored = repository().join("tests/data").join(name);
    if vendored.is_dir() {
        return vendored;
    }
    let root = std::env::var_os("POSEKIT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repository().join("../shared/data"));
    root.join(name)
}

/// [`dataset_path`] for a test: `None` (the test skips, saying so) where absent, a failure when
/// `CI=true`.
pub fn dataset(name: &str) -> Option<PathBuf> {
    let dir = dataset_path(name);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("real data set {name} not found at {} (set POSEKIT_DATA)", dir.display());
    }
    eprintln!("skipping: real data set {name} not found at {} (set POSEKIT_DATA)", dir.display());
    None
}

/// The board points `(X, Y)` of a view and their pixels `(u, v)`.
pub type Correspondences = (Vec<Vector2<f64>>, Vec<Vector2<f64>>);

/// One view of a corner file: its `image_id`, the board points `(X, Y)` and the pixels `(u, v)`.
pub type CornerView = (String, Vec<Vector2<f64>>, Vec<Vector2<f64>>);

/// A corner file (`image_id,corner_id,u,v,X,Y,Z`, the data sets' layout) grouped by image in
/// file order; `None` when it cannot be read. Planar boards only (`Z = 0`).
pub fn corner_views(path: &Path) -> Option<Vec<CornerView>> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut order = vec![];
    let mut map: BTreeMap<String, Correspondences> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let n = |i: usize| f[i].parse::<f64>().expect("a number in the corner file");
        let e = map.entry(f[0].to_string()).or_insert_with(|| {
            order.push(f[0].to_string());
            (vec![], vec![])
        });
        assert_eq!(n(6), 0.0, "planar targets only");
        e.0.push(Vector2::new(n(4), n(5)));
        e.1.push(Vector2::new(n(2), n(3)));
    }
    Some(
        order
            .into_iter()
            .map(|k| {
                let (o, i) = map.remove(&k).expect("every image id was inserted");
                (k, o, i)
            })
            .collect(),
    )
}
