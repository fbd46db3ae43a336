//! `RigidTransform`: scipy 1.16's class of the same name for stacks of poses, over the core's
//! `Se3` (composition, inverse, exp and log, the screw motion behind `**`).

use super::*;
use numpy::PyArrayMethods;
use pyo3::exceptions::PyTypeError;

/// Rigid transforms (rotation and translation), one or a stack, with scipy 1.16's
/// ``RigidTransform`` interface: ``from_matrix`` / ``as_matrix`` (4 x 4), ``from_rotation``,
/// ``from_translation``, ``from_components`` / ``as_components``, ``from_exp_coords`` /
/// ``as_exp_coords`` (``[rx, ry, rz, vx, vy, vz]``, rotation first as in scipy), ``identity``,
/// ``concatenate``, ``apply``, ``inv``, ``*`` (composition), ``**`` (the screw motion: ``(b *
/// a.inv()) ** s * a`` interpolates from ``a`` to ``b``), indexing, ``len``. The maths is the
/// core's ``Se3``. A pose of posekit (world to camera) converts with ``from_pose``.
///
/// >>> import numpy as np, posekit
/// >>> T = posekit.RigidTransform.from_components([1, 0, 0], posekit.Rotation.from_rotvec([0, 0, np.pi / 2]))
/// >>> np.round(T.apply([1.0, 0, 0]), 9).tolist()
/// [1.0, 1.0, 0.0]
/// >>> half = T ** 0.5
/// >>> bool(np.allclose((half * half).as_matrix(), T.as_matrix()))
/// True
#[pyclass(module = "posekit", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct RigidTransform {
    t: Vec<Se3<f64>>,
    single: bool,
}

impl RigidTransform {
    fn build(t: Vec<Se3<f64>>, single: bool) -> Self {
        Self { t, single }
    }

    /// Pairs of two operands, one of which may be single (broadcast); scipy's length rule.
    fn zip_with<F: Fn(&Se3<f64>, &Se3<f64>) -> PyResult<Se3<f64>>>(&self, o: &Self, f: F) -> PyResult<Self> {
        let (n, m) = (self.t.len(), o.t.len());
        let out: PyResult<Vec<Se3<f64>>> = match (n, m) {
            _ if n == m => self.t.iter().zip(&o.t).map(|(a, b)| f(a, b)).collect(),
            (1, _) => o.t.iter().map(|b| f(&self.t[0], b)).collect(),
            (_, 1) => self.t.iter().map(|a| f(a, &o.t[0])).collect(),
            _ => return Err(verr(format!("expected equal numbers of transforms or one, got {n} and {m}"))),
        };
        Ok(Self::build(out?, self.single && o.single))
    }
}

/// 4 x 4 matrices, (4, 4) or (N, 4, 4): their numbers row by row, and whether there was one.
fn matrices(matrix: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, bool)> {
    let (v, shape) = floats(matrix, "matrix")?;
    match shape.as_slice() {
        [4, 4] => Ok((v, true)),
        [_, 4, 4] => Ok((v, false)),
        s => Err(shape_error("matrix", "(4, 4) or (N, 4, 4)", s)),
    }
}

/// Rows of `C` numbers: one (single) or many; `name` names the argument in errors.
fn stack_rows<const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<[f64; C]>, bool)> {
    let (v, shape) = floats(obj, name)?;
    match shape.as_slice() {
        [c] if *c == C => Ok((vec![core::array::from_fn(|i| v[i])], true)),
        [_, c] if *c == C => Ok((v.chunks(C).map(|r| core::array::from_fn(|i| r[i])).collect(), false)),
        s => Err(shape_error(name, &format!("({C},) or (N, {C})"), s)),
    }
}

fn rotations_of(rotation: &Bound<'_, PyAny>) -> PyResult<(Vec<CoreRotation<f64>>, bool)> {
    if let Ok(r) = rotation.extract::<Rotation>() {
        let single = r.single_flag();
        return Ok((r.rotations(), single));
    }
    // Any object with scipy's as_matrix (scipy's own Rotation).
    let m = rotation
        .call_method0("as_matrix")
        .map_err(|_| verr("rotation: expected a posekit.Rotation or a scipy Rotation".into()))?;
    let (v, shape) = floats(&m, "rotation")?;
    let single = shape.len() == 2;
    let ms: PyResult<Vec<CoreRotation<f64>>> = v
        .chunks(9)
        .map(|c| CoreRotation::try_from_matrix(&Matrix3::from_row_slice(c)).map_err(|e| err("rotation", e)))
        .collect();
    Ok((ms?, single))
}

#[pymethods]
impl RigidTransform {
    /// From 4 x 4 matrices ``[[R, t], [0, 0, 0, 1]]``, (4, 4) or (N, 4, 4); the rotation part is
    /// projected onto SO(3) (scipy orthonormalizes it too), a last row other than ``[0, 0, 0, 1]``
    /// is a ValueError.
    ///
    /// >>> import numpy as np, posekit
    /// >>> posekit.RigidTransform.from_matrix(np.eye(4)).as_exp_coords().tolist()
    /// [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    #[staticmethod]
    fn from_matrix(matrix: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, single) = matrices(matrix)?;
        let mut out = Vec::with_capacity(v.len() / 16);
        for (k, c) in v.chunks(16).enumerate() {
            if c[12..16] != [0.0, 0.0, 0.0, 1.0] {
                return Err(verr(format!(
                    "matrix[{k}]: the last row must be [0, 0, 0, 1], got {:?}",
                    &c[12..16]
                )));
            }
            let r = Matrix3::new(c[0], c[1], c[2], c[4], c[5], c[6], c[8], c[9], c[10]);
            let rot = CoreRotation::project(&r).map_err(|e| err("matrix", e))?;
            out.push(Se3::new(rot, Vector3::new(c[3], c[7], c[11])));
        }
        Ok(Self::build(out, single))
    }

    /// Pure rotations, from a posekit (or scipy) Rotation.
    ///
    /// >>> import posekit
    /// >>> posekit.RigidTransform.from_rotation(posekit.Rotation.identity(2)).single
    /// False
    #[staticmethod]
    fn from_rotation(rotation: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (r, single) = rotations_of(rotation)?;
        Ok(Self::build(r.into_iter().map(|r| Se3::new(r, Vector3::zeros())).collect(), single))
    }

    /// Pure translations, (3,) or (N, 3).
    ///
    /// >>> import posekit
    /// >>> posekit.RigidTransform.from_translation([1, 2, 3]).translation.tolist()
    /// [1.0, 2.0, 3.0]
    #[staticmethod]
    fn from_translation(translation: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (t, single) = stack_rows::<3>(translation, "translation")?;
        Ok(Self::build(
            t.iter().map(|t| Se3::new(CoreRotation::identity(), Vector3::from(*t))).collect(),
            single,
        ))
    }

    /// ``x -> R x + t`` from a translation and a rotation (the rotation applied first).
    ///
    /// >>> import numpy as np, posekit
    /// >>> T = posekit.RigidTransform.from_components([1, 0, 0], posekit.Rotation.from_rotvec([0, 0, np.pi / 2]))
    /// >>> np.round(T.apply([1.0, 0, 0]), 9).tolist()
    /// [1.0, 1.0, 0.0]
    #[staticmethod]
    fn from_components(translation: &Bound<'_, PyAny>, rotation: &Bound<'_, PyAny>) -> PyResult<Self> {
        let a = Self::from_translation(translation)?;
        let b = Self::from_rotation(rotation)?;
        a.zip_with(&b, |t, r| Ok(Se3::new(r.rotation, t.translation)))
    }

    /// From exponential coordinates ``[rx, ry, rz, vx, vy, vz]``, (6,) or (N, 6): the matrix
    /// exponential of the twist (the core's ``Se3::exp`` of ``[v; w]``).
    ///
    /// >>> import numpy as np, posekit
    /// >>> np.round(posekit.RigidTransform.from_exp_coords([0, 0, 0, 1, 2, 3]).translation, 12).tolist()
    /// [1.0, 2.0, 3.0]
    #[staticmethod]
    fn from_exp_coords(exp_coords: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, single) = stack_rows::<6>(exp_coords, "exp_coords")?;
        let out: PyResult<Vec<Se3<f64>>> = v
            .iter()
            .map(|e| {
                Se3::exp(&nalgebra::Vector6::new(e[3], e[4], e[5], e[0], e[1], e[2]))
                    .map_err(|x| err("exp_coords", x))
            })
            .collect();
        Ok(Self::build(out?, single))
    }

    /// A posekit Pose (world to camera) as a transform.
    ///
    /// >>> import numpy as np, posekit
    /// >>> posekit.RigidTransform.from_pose(posekit.Pose(np.eye(3), [0, 0, 5])).translation.tolist()
    /// [0.0, 0.0, 5.0]
    #[staticmethod]
    fn from_pose(pose: &Pose) -> Self {
        Self::build(vec![pose.inner], true)
    }

    /// The identity, or a stack of ``num`` identities.
    ///
    /// >>> import posekit
    /// >>> len(posekit.RigidTransform.identity(3))
    /// 3
    #[staticmethod]
    #[pyo3(signature = (num=None))]
    fn identity(num: Option<usize>) -> Self {
        match num {
            None => Self::build(vec![Se3::identity()], true),
            Some(n) => Self::build(vec![Se3::identity(); n], false),
        }
    }

    /// One stack of the transforms given (singles and stacks).
    ///
    /// >>> import posekit
    /// >>> I = posekit.RigidTransform.identity()
    /// >>> len(posekit.RigidTransform.concatenate([I, posekit.RigidTransform.identity(2)]))
    /// 3
    #[staticmethod]
    fn concatenate(transforms: Vec<RigidTransform>) -> Self {
        Self::build(transforms.into_iter().flat_map(|t| t.t).collect(), false)
    }

    /// The 4 x 4 matrices, (4, 4) or (N, 4, 4).
    ///
    /// >>> import posekit
    /// >>> posekit.RigidTransform.identity(2).as_matrix().shape
    /// (2, 4, 4)
    fn as_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.t.iter().flat_map(|t| row_major4(&t.to_matrix())).collect();
        let a = numpy::PyArray1::from_vec(py, v);
        let shape: Vec<usize> = if self.single { vec![4, 4] } else { vec![self.t.len(), 4, 4] };
        a.reshape(shape).map(|a| a.into_any())
    }

    /// ``(translation, rotation)``: (3,) or (N, 3), and a posekit Rotation.
    ///
    /// >>> import posekit
    /// >>> t, r = posekit.RigidTransform.from_translation([1, 2, 3]).as_components()
    /// >>> t.tolist(), r.magnitude()
    /// ([1.0, 2.0, 3.0], 0.0)
    fn as_components<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Rotation)> {
        Ok((self.translation(py)?, self.rotation()))
    }

    /// Exponential coordinates ``[rx, ry, rz, vx, vy, vz]`` (the core's ``Se3::log``).
    ///
    /// >>> import numpy as np, posekit
    /// >>> e = [0.1, -0.2, 0.3, 1.0, 2.0, 3.0]
    /// >>> bool(np.allclose(posekit.RigidTransform.from_exp_coords(e).as_exp_coords(), e))
    /// True
    fn as_exp_coords<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = Vec::with_capacity(6 * self.t.len());
        for t in &self.t {
            let x = t.log().map_err(|e| err("as_exp_coords", e))?;
            v.extend([x[3], x[4], x[5], x[0], x[1], x[2]]);
        }
        self.rows_out(py, v, 6)
    }

    /// The translations, (3,) or (N, 3).
    #[getter]
    fn translation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> =
            self.t.iter().flat_map(|t| t.translation.iter().copied().collect::<Vec<_>>()).collect();
        self.rows_out(py, v, 3)
    }

    /// The rotations, a posekit Rotation.
    #[getter]
    fn rotation(&self) -> Rotation {
        Rotation::from_core(self.t.iter().map(|t| t.rotation).collect(), self.single)
    }

    /// ``R x + t`` of vectors (3,) or (N, 3), one transform for all or one each; with
    /// ``inverse=True`` the inverse transform's.
    ///
    /// >>> import numpy as np, posekit
    /// >>> T = posekit.RigidTransform.from_translation([1, 0, 0])
    /// >>> T.apply([[0, 0, 0], [1, 1, 1]], inverse=True).tolist()
    /// [[-1.0, 0.0, 0.0], [0.0, 1.0, 1.0]]
    #[pyo3(signature = (vector, inverse=false))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        vector: &Bound<'py, PyAny>,
        inverse: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (p, single) = stack_rows::<3>(vector, "vector")?;
        let (n, m) = (self.t.len(), p.len());
        if n != m && n != 1 && m != 1 {
            return Err(verr(format!("vector: {m} vectors for {n} transforms")));
        }
        let k = n.max(m);
        let mut v = Vec::with_capacity(3 * k);
        for i in 0..k {
            let t = self.t[if n == 1 { 0 } else { i }];
            let t = if inverse { t.inverse() } else { t };
            let q = t.transform_point(&Vector3::from(p[if m == 1 { 0 } else { i }]));
            v.extend([q.x, q.y, q.z]);
        }
        let out = Self { t: vec![], single: self.single && single };
        out.rows_out(py, v, 3)
    }

    /// The inverse transforms.
    ///
    /// >>> import numpy as np, posekit
    /// >>> T = posekit.RigidTransform.from_exp_coords([0.1, 0.2, 0.3, 1, 2, 3])
    /// >>> bool(np.allclose((T * T.inv()).as_matrix(), np.eye(4)))
    /// True
    fn inv(&self) -> Self {
        Self::build(self.t.iter().map(|t| t.inverse()).collect(), self.single)
    }

    fn __mul__(&self, other: &RigidTransform) -> PyResult<Self> {
        self.zip_with(other, |a, b| Ok(*a * *b))
    }

    /// ``T ** s``: the screw motion ``exp(s log T)`` (``s = -1`` the inverse, ``0`` the
    /// identity).
    fn __pow__(&self, n: f64, modulo: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        if modulo.is_some_and(|m| !m.is_none()) {
            return Err(PyTypeError::new_err("pow() with a modulus is not defined for transforms"));
        }
        if !n.is_finite() {
            return Err(verr(format!("power: expected a finite number, got {n}")));
        }
        let out: PyResult<Vec<Se3<f64>>> = self
            .t
            .iter()
            .map(|t| {
                let x = t.log().map_err(|e| err("power", e))?;
                Se3::exp(&(x * n)).map_err(|e| err("power", e))
            })
            .collect();
        Ok(Self::build(out?, self.single))
    }

    /// True for one transform, False for a stack.
    #[getter]
    fn single(&self) -> bool {
        self.single
    }

    fn __len__(&self) -> PyResult<usize> {
        if self.single {
            return Err(PyTypeError::new_err("a single transform has no len()"));
        }
        Ok(self.t.len())
    }

    fn __getitem__(&self, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        if self.single {
            return Err(PyTypeError::new_err("a single transform is not subscriptable"));
        }
        Ok(match pick(index, self.t.len(), "transforms")? {
            Pick::One(i) => Self::build(vec![self.t[i]], true),
            Pick::Many(v) => Self::build(v.iter().map(|&i| self.t[i]).collect(), false),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "RigidTransform.from_matrix({:?})",
            self.t.iter().map(|t| row_major4(&t.to_matrix())).collect::<Vec<_>>()
        )
    }

    /// From 4 x 4 matrices whose rotation part is a rotation already (kept bit for bit: what
    /// pickling uses); not one to tolerance is a ValueError.
    #[staticmethod]
    fn _from_raw_matrix(matrix: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, single) = matrices(matrix)?;
        let out: PyResult<Vec<Se3<f64>>> = v
            .chunks(16)
            .map(|c| {
                let m = nalgebra::Matrix4::from_row_slice(c);
                Se3::try_from_matrix(&m).map_err(|e| err("matrix", e))
            })
            .collect();
        Ok(Self::build(out?, single))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py.import("posekit._posekit")?.getattr("RigidTransform")?.getattr("_from_raw_matrix")?;
        Ok((f, PyTuple::new(py, [self.as_matrix(py)?])?))
    }
}

impl RigidTransform {
    fn rows_out<'py>(&self, py: Python<'py>, v: Vec<f64>, width: usize) -> PyResult<Bound<'py, PyAny>> {
        let k = v.len() / width;
        let a = numpy::PyArray1::from_vec(py, v);
        if self.single && k == 1 {
            Ok(a.into_any())
        } else {
            a.reshape(vec![k, width]).map(|a| a.into_any())
        }
    }
}

fn row_major4(m: &nalgebra::Matrix4<f64>) -> [f64; 16] {
    core::array::from_fn(|k| m[(k / 4, k % 4)])
}
