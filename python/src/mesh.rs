//! `linedraw.Mesh` and `linedraw.load`.

use crate::arrays::{read_faces, read_vertices, rows_array, vec3_array};
use crate::errors::load_error;
use crate::surface::PySurface;
use linedraw_core::{Mesh, Surface};
use numpy::PyArray2;
use pyo3::prelude::*;

/// A triangle mesh: vertex positions (object space, the file's units) and counter-clockwise
/// triangles.
///
/// ``Mesh(vertices, faces)`` copies a float32 or float64 ``(n, 3)`` array and an integer
/// ``(m, 3)`` array of any memory layout once into the library's mesh. ``linedraw.load`` reads
/// a file. ``mesh.prepare()`` computes what every view needs (normals, curvature, feature
/// size, bounding sphere) and returns a :class:`Surface`.
#[pyclass(name = "Mesh", module = "linedraw", frozen)]
pub struct PyMesh {
    pub(crate) mesh: Mesh,
    pub(crate) name: String,
}

#[pymethods]
impl PyMesh {
    /// A mesh from arrays: ``vertices`` float32/float64 of shape ``(n, 3)`` (finite), ``faces``
    /// of any integer dtype and shape ``(m, 3)``, each index in ``0..n``.
    ///
    /// Raises ``TypeError`` for a wrong dtype, ``ValueError`` for a wrong shape, an empty
    /// array, a NaN or infinite coordinate or an index out of range (each naming the shape,
    /// vertex or face).
    #[new]
    #[pyo3(signature = (vertices, faces, name = "mesh".to_string()))]
    fn new(vertices: &Bound<'_, PyAny>, faces: &Bound<'_, PyAny>, name: String) -> PyResult<Self> {
        let positions = read_vertices(vertices)?;
        let faces = read_faces(faces, positions.len())?;
        Ok(PyMesh {
            mesh: Mesh::new(positions, faces),
            name,
        })
    }

    /// A mesh from a ``trimesh.Trimesh`` (its ``vertices`` and ``faces`` arrays, copied once;
    /// the same checks as ``Mesh(vertices, faces)``). trimesh itself is not needed to call
    /// this: any object with those two attributes works.
    #[staticmethod]
    #[pyo3(signature = (mesh, name = "mesh".to_string()))]
    fn from_trimesh(mesh: &Bound<'_, PyAny>, name: String) -> PyResult<Self> {
        let vertices = mesh.getattr("vertices")?;
        let faces = mesh.getattr("faces")?;
        Self::new(&vertices, &faces, name)
    }

    /// The mesh's name: the file stem, the built-in shape's name, or the ``name`` given.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Vertex positions, a new float32 array of shape ``(n, 3)``, object space.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3_array(py, &self.mesh.positions)
    }

    /// Triangles, a new uint32 array of shape ``(m, 3)``.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        rows_array(py, &self.mesh.faces)
    }

    /// Number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }

    /// Number of triangles.
    #[getter]
    fn face_count(&self) -> usize {
        self.mesh.face_count()
    }

    /// Prepares the surface once for every view (normals, point areas, curvature and its
    /// derivative, bounding sphere, feature size, BVH); the GIL is released meanwhile.
    fn prepare(&self, py: Python<'_>) -> PySurface {
        let mesh = self.mesh.clone();
        let surf = py.detach(move || Surface::prepare(mesh));
        PySurface {
            surf,
            name: self.name.clone(),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "<linedraw.Mesh '{}': {} vertices, {} faces>",
            self.name,
            self.mesh.vertex_count(),
            self.mesh.face_count()
        )
    }
}

/// Reads a mesh file (PLY, OBJ, OFF, STL, and whatever else ``linedraw`` reads) or a built-in
/// shape (``"builtin:torus"``), as the command line does. The GIL is released meanwhile.
///
/// Raises ``linedraw.LoadError`` naming the file and what is wrong.
#[pyfunction]
pub fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<PyMesh> {
    let spec = path.to_string_lossy().into_owned();
    let (name, mesh) = py
        .detach(move || linedraw_core::io::load_spec(&spec))
        .map_err(load_error)?;
    Ok(PyMesh { mesh, name })
}
