//! Reading correspondences and calibration corners from CSV: a header naming the columns (any
//! order, any case), `#` comments, blank lines; every malformed line reported as `FILE:LINE:
//! reason`. Correspondences stream frame by frame, so that memory is bounded by a frame.

use crate::error::CliError;
use nalgebra::{Vector2, Vector3};
use std::collections::HashSet;
use std::io::Read;

/// One frame (or calibration view): its name, the line it starts on, its points.
#[derive(Debug, Clone)]
pub struct Frame {
    pub id: String,
    pub line: u64,
    pub points: Vec<Vector3<f64>>,
    pub pixels: Vec<Vector2<f64>>,
}

/// The source of a CSV: a file or standard input (`-`).
pub fn open(path: &str) -> Result<(Box<dyn Read + Send>, Option<u64>), CliError> {
    if path == "-" {
        return Ok((Box::new(std::io::stdin()), None));
    }
    let f = std::fs::File::open(path).map_err(|e| CliError::Io(format!("{path}: {e}")))?;
    let len = f.metadata().ok().map(|m| m.len());
    Ok((Box::new(std::io::BufReader::with_capacity(1 << 16, f)), len))
}

struct Columns {
    group: Option<usize>,
    x: usize,
    y: usize,
    z: Option<usize>,
    u: usize,
    v: usize,
    count: usize,
}

fn find(headers: &csv::StringRecord, name: &str) -> Option<usize> {
    headers.iter().position(|h| h.trim().eq_ignore_ascii_case(name))
}

/// Streams frames of `X,Y,Z,u,v` (optional `frame` and `id` columns) or, with `group = "view"`
/// and `need_z = false`, calibration views of `view,X,Y[,Z],u,v`.
pub struct FrameReader {
    file: String,
    reader: csv::Reader<Box<dyn Read + Send>>,
    cols: Columns,
    record: csv::StringRecord,
    pending: Option<Frame>,
    seen: HashSet<String>,
    done: bool,
    /// Points must lie on Z = 0 (a planar calibration target).
    pub require_zero_z: bool,
    /// Bytes read so far (for the progress bar).
    pub position: u64,
}

impl FrameReader {
    /// `group`: the column that names the frame (`frame` for poses, `view` for calibration);
    /// `group_required`: whether it must be present.
    pub fn new(
        path: &str,
        group: &str,
        group_required: bool,
        need_z: bool,
    ) -> Result<(Self, Option<u64>), CliError> {
        let (src, len) = open(path)?;
        let name = if path == "-" { "<stdin>" } else { path };
        Ok((Self::from_reader(name, src, group, group_required, need_z)?, len))
    }

    /// From any reader; `name` is what error messages call it.
    pub fn from_reader(
        name: &str,
        src: Box<dyn Read + Send>,
        group: &str,
        group_required: bool,
        need_z: bool,
    ) -> Result<Self, CliError> {
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(src);
        let file = name.to_string();
        let headers = reader.headers().map_err(|e| csv_error(&file, &e))?.clone();
        let at = |line| CliError::Input { file: file.clone(), line, reason: String::new() };
        let missing = |name: &str| {
            let mut e = at(1);
            if let CliError::Input { reason, .. } = &mut e {
                *reason = format!(
                    "the header has no column {name:?} (found: {}); a header line naming the columns is required",
                    headers.iter().collect::<Vec<_>>().join(",")
                );
            }
            e
        };
        if headers.is_empty() || headers.iter().all(|h| h.trim().is_empty()) {
            return Err(missing("X"));
        }
        // Frames and views are also found as `image_id` or `image` (the layout of the real data
        // sets and of many detectors' dumps).
        let group_col =
            find(&headers, group).or_else(|| find(&headers, "image_id")).or_else(|| find(&headers, "image"));
        let cols = Columns {
            group: group_col,
            x: find(&headers, "X").ok_or_else(|| missing("X"))?,
            y: find(&headers, "Y").ok_or_else(|| missing("Y"))?,
            z: find(&headers, "Z"),
            u: find(&headers, "u").ok_or_else(|| missing("u"))?,
            v: find(&headers, "v").ok_or_else(|| missing("v"))?,
            count: headers.len(),
        };
        if need_z && cols.z.is_none() {
            return Err(missing("Z"));
        }
        if group_required && cols.group.is_none() {
            return Err(missing(group));
        }
        Ok(Self {
            file,
            reader,
            cols,
            record: csv::StringRecord::new(),
            pending: None,
            seen: HashSet::new(),
            done: false,
            require_zero_z: false,
            position: 0,
        })
    }

    fn err(&self, line: u64, reason: String) -> CliError {
        CliError::Input { file: self.file.clone(), line, reason }
    }

    /// The next whole frame, or `None` at the end of the input.
    pub fn next_frame(&mut self) -> Result<Option<Frame>, CliError> {
        if self.done {
            return Ok(self.pending.take());
        }
        loop {
            let more = self.reader.read_record(&mut self.record).map_err(|e| csv_error(&self.file, &e))?;
            self.position = self.reader.position().byte();
            if !more {
                self.done = true;
                return Ok(self.pending.take());
            }
            let line = self.record.position().map_or(0, |p| p.line());
            if self.record.len() == 1 && self.record[0].is_empty() {
                continue; // a blank line
            }
            if self.record.len() < self.cols.count {
                return Err(self
                    .err(line, format!("{} fields, the header has {}", self.record.len(), self.cols.count)));
            }
            let num = |idx: usize, name: &str| -> Result<f64, CliError> {
                let s = &self.record[idx];
                let v: f64 =
                    s.parse().map_err(|_| self.err(line, format!("{name}: {s:?} is not a number")))?;
                if !v.is_finite() {
                    return Err(self.err(line, format!("{name}: {s} is not finite")));
                }
                Ok(v)
            };
            let p = Vector3::new(
                num(self.cols.x, "X")?,
                num(self.cols.y, "Y")?,
                match self.cols.z {
                    Some(z) => num(z, "Z")?,
                    None => 0.0,
                },
            );
            if self.require_zero_z && p.z != 0.0 {
                return Err(self.err(line, format!("Z = {}: a planar calibration target has Z = 0", p.z)));
            }
            let q = Vector2::new(num(self.cols.u, "u")?, num(self.cols.v, "v")?);
            let id = self.cols.group.map_or_else(|| "0".to_string(), |g| self.record[g].to_string());
            if id.is_empty() {
                return Err(self.err(line, "the frame name is empty".into()));
            }
            match &mut self.pending {
                Some(f) if f.id == id => {
                    f.points.push(p);
                    f.pixels.push(q);
                }
                _ => {
                    if !self.seen.insert(id.clone()) {
                        return Err(self.err(
                            line,
                            format!("frame {id:?} appears again after other frames; keep each frame's rows together"),
                        ));
                    }
                    let next = Frame { id, line, points: vec![p], pixels: vec![q] };
                    if let Some(done) = self.pending.replace(next) {
                        return Ok(Some(done));
                    }
                }
            }
        }
    }
}

fn csv_error(file: &str, e: &csv::Error) -> CliError {
    let line = e.position().map_or(0, |p| p.line());
    match e.kind() {
        csv::ErrorKind::Io(io) => CliError::Io(format!("{file}: {io}")),
        csv::ErrorKind::Utf8 { .. } => {
            CliError::Input { file: file.into(), line, reason: "not valid UTF-8".into() }
        }
        _ => CliError::Input { file: file.into(), line, reason: e.to_string() },
    }
}
