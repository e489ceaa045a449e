//! Python bindings of hstmm (`hstmm._hstmm`, wrapped by `hstmm/__init__.py`).
//!
//! Files are read by the project's readers; `segment`, `morph` and `estimate` run the `hstmm`
//! commands in-process (`hstmm::cli::embedded`): the same parsing, checks, numbers and JSON as
//! the command line, with motions given from numpy passed in memory. The GIL is released while
//! a file is read or a command runs.

use std::ffi::OsString;
use std::path::PathBuf;
use std::sync::Arc;

use hstmm::formats::{csv_columns::ColumnMapping, LengthUnit, ReadOptions};
use hstmm::motion::UpAxis;
use hstmm::Motion;
use numpy::ndarray::{Array2, Array3};
use numpy::{PyArray2, PyArray3, PyReadonlyArray3};
use pyo3::prelude::*;

pyo3::create_exception!(
    hstmm,
    HstmmError,
    pyo3::exceptions::PyException,
    "An error of hstmm: a file that cannot be read, an argument or value that cannot be used, \
     or an output that cannot be written. The message says what and where."
);

fn error(e: impl std::fmt::Display) -> PyErr {
    HstmmError::new_err(e.to_string())
}

/// A motion: named 3-D points sampled at a fixed rate, in metres.
///
/// `Motion(positions, names, rate, name="motion", up="y")` builds one from a float array of
/// frames x points x 3 (metres; NaN marks a point missing in a frame), the point names and the
/// rate in frames per second. `hstmm.read(path)` reads one from a file.
#[pyclass(name = "Motion", module = "hstmm", frozen)]
struct PyMotion {
    inner: Arc<Motion>,
}

#[pymethods]
impl PyMotion {
    #[new]
    #[pyo3(signature = (positions, names, rate, name = "motion", up = "y"))]
    fn new(
        positions: PyReadonlyArray3<'_, f64>,
        names: Vec<String>,
        rate: f64,
        name: &str,
        up: &str,
    ) -> PyResult<Self> {
        let view = positions.as_array();
        let (frames, points, xyz) = view.dim();
        if xyz != 3 {
            return Err(error(format!(
                "positions: the last axis has {xyz} values, a point needs 3 (frames x points x 3)"
            )));
        }
        if points != names.len() {
            return Err(error(format!(
                "positions hold {points} points but {} names are given",
                names.len()
            )));
        }
        let up = parse_up(up)?;
        let mut values = Vec::with_capacity(frames * points * 3);
        let mut present = Vec::with_capacity(frames * points);
        for f in 0..frames {
            for p in 0..points {
                let xyz = [view[[f, p, 0]], view[[f, p, 1]], view[[f, p, 2]]];
                present.push(xyz.iter().all(|v| !v.is_nan()));
                values.extend(xyz);
            }
        }
        let mut motion = Motion::new(name, rate, names, values, Some(present)).map_err(error)?;
        motion.up_axis = up;
        motion.edges = hstmm::motion::marker_edges(motion.point_names());
        Ok(Self {
            inner: Arc::new(motion),
        })
    }

    /// Positions in metres, frames x points x 3; NaN where a point is missing.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let m = &self.inner;
        let mut values = m.positions_m().to_vec();
        for (sample, &seen) in m.present().iter().enumerate() {
            if !seen {
                values[sample * 3..sample * 3 + 3].fill(f64::NAN);
            }
        }
        let array =
            Array3::from_shape_vec((m.frame_count(), m.point_count(), 3), values).map_err(error)?;
        Ok(PyArray3::from_owned_array(py, array))
    }

    /// Whether each point was seen in each frame, frames x points.
    #[getter]
    fn present<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let m = &self.inner;
        let array =
            Array2::from_shape_vec((m.frame_count(), m.point_count()), m.present().to_vec())
                .map_err(error)?;
        Ok(PyArray2::from_owned_array(py, array))
    }

    /// The point names (for BVH: every joint, then `<joint>_End` after a joint with an end site).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.point_names().to_vec()
    }

    /// Frames per second.
    #[getter]
    fn rate(&self) -> f64 {
        self.inner.fps()
    }

    /// The motion's name (a file's stem).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The axis that points up: "y" or "z".
    #[getter]
    fn up(&self) -> &'static str {
        match self.inner.up_axis {
            UpAxis::Y => "y",
            UpAxis::Z => "z",
        }
    }

    /// The BVH joints, parent first, when the motion came from BVH; else None.
    #[getter]
    fn joints(&self) -> Option<Vec<String>> {
        let sk = self.inner.skeleton()?;
        Some(sk.joints.iter().map(|j| j.name.clone()).collect())
    }

    /// Writes the motion in the format the extension names (.trc, .csv, .bvh, .gltf, .glb);
    /// returns the format's name.
    fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<String> {
        let motion = self.inner.clone();
        py.detach(move || hstmm::formats::write_file(&motion, &path))
            .map(|f| f.to_string())
            .map_err(error)
    }

    fn __len__(&self) -> usize {
        self.inner.frame_count()
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "Motion({:?}: {} frames x {} points at {} fps, {} up)",
            m.name,
            m.frame_count(),
            m.point_count(),
            m.fps(),
            self.up()
        )
    }
}

fn parse_up(up: &str) -> PyResult<UpAxis> {
    match up.to_ascii_lowercase().as_str() {
        "y" => Ok(UpAxis::Y),
        "z" => Ok(UpAxis::Z),
        _ => Err(error(format!("up: {up:?} is neither \"y\" nor \"z\""))),
    }
}

/// Reads a motion file (BVH, C3D, TRC, CSV, UNIPEN) with the project's readers.
///
/// `units`: the length unit of BVH files (mm, cm, in, cmu, m) instead of the guessed one;
/// `up`: "y" or "z" instead of the one the data decides; `columns`: the column layout of a CSV
/// file that does not follow the documented one (the syntax of `hstmm ... --columns`).
#[pyfunction]
#[pyo3(signature = (path, *, units = None, up = None, columns = None))]
fn read(
    py: Python<'_>,
    path: PathBuf,
    units: Option<&str>,
    up: Option<&str>,
    columns: Option<&str>,
) -> PyResult<PyMotion> {
    let bvh_units = units
        .map(|u| {
            LengthUnit::parse(u)
                .ok_or_else(|| error(format!("units: {u:?} is not one of mm, cm, in, cmu, m")))
        })
        .transpose()?;
    let csv_columns = columns
        .map(|c| ColumnMapping::parse(c).map_err(|e| error(format!("columns: {e}"))))
        .transpose()?;
    let options = ReadOptions {
        bvh_units,
        csv_columns,
        up: up.map(parse_up).transpose()?,
        ..ReadOptions::default()
    };
    let (_, motion) = py
        .detach(move || hstmm::formats::read_file_with(&path, &options))
        .map_err(error)?;
    Ok(PyMotion {
        inner: Arc::new(motion),
    })
}

/// Runs an `hstmm` command line in-process (the program name left out); `memory:N` in place
/// of a file names `inputs[N]`. Returns the lines it printed, its notes (what it would say on
/// stderr) and the motions it wrote, each with the name it was written to.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn run_command(
    py: Python<'_>,
    args: Vec<String>,
    inputs: Vec<PyRef<'_, PyMotion>>,
) -> PyResult<(Vec<String>, Vec<String>, Vec<(String, PyMotion)>)> {
    let inputs: Vec<Motion> = inputs.iter().map(|m| (*m.inner).clone()).collect();
    let args: Vec<OsString> = args.into_iter().map(OsString::from).collect();
    let outcome = py
        .detach(move || hstmm::cli::embedded::run(args, inputs))
        .map_err(error)?;
    let results = outcome
        .results
        .into_iter()
        .map(|(name, m)| (name, PyMotion { inner: Arc::new(m) }))
        .collect();
    Ok((outcome.lines, outcome.notes, results))
}

#[pymodule]
fn _hstmm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMotion>()?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(run_command, m)?)?;
    m.add("HstmmError", m.py().get_type::<HstmmError>())?;
    m.add("MEMORY_PREFIX", hstmm::cli::embedded::MEMORY_PREFIX)?;
    Ok(())
}
