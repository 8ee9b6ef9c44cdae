//! `linedraw.Surface`: a prepared surface; its lines, drawings and curvature.

use crate::arrays::{columns_array, rows_array, vec3_array};
use crate::cameras::{lines_camera, render_camera, vec3_arg};
use crate::errors::param_error;
use crate::options::{Settings, option_pairs, settings_from};
use linedraw_core::export::{ExportError, ImageFormat, export_image};
use linedraw_core::{Camera, LineType, NO_EDGE, Segment, Surface, View};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

/// A prepared surface (``Mesh.prepare()``): normals, curvature and its derivative, the
/// bounding sphere and the feature size, computed once for any number of views.
#[pyclass(name = "Surface", module = "linedraw", frozen)]
pub struct PySurface {
    pub(crate) surf: Surface,
    pub(crate) name: String,
}

/// Fields and extraction for one view, in the command line's order (face, then line type).
pub(crate) fn extract(surf: &Surface, view: &View, s: &Settings) -> Vec<Segment> {
    let mut segs = linedraw_core::extract::extract_view(surf, view, s.fields, &s.extract);
    linedraw_core::lines::sort_segments(&mut segs);
    segs
}

#[pymethods]
impl PySurface {
    /// The mesh's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.surf.vertex_count()
    }

    /// Number of triangles.
    #[getter]
    fn face_count(&self) -> usize {
        self.surf.face_count()
    }

    /// rtsc's feature size estimate, object units (the unit of every threshold).
    #[getter]
    fn feature_size(&self) -> f32 {
        self.surf.feature_size()
    }

    /// The bounding sphere: ``((cx, cy, cz), radius)``, object space.
    #[getter]
    fn bsphere(&self) -> ([f32; 3], f32) {
        let s = self.surf.bsphere();
        (s.center.to_array(), s.radius)
    }

    /// Per-vertex arrays: ``positions``, ``normals``, ``pdir1``, ``pdir2`` (float32
    /// ``(n, 3)``), ``curv1``, ``curv2`` (float32 ``(n,)``, principal curvatures in 1/object
    /// units, ``|curv1| >= |curv2|``) and ``dcurv`` (float32 ``(n, 4)``), as ``linedraw
    /// curvature`` prints them.
    fn curvature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.surf;
        let c = s.view_inputs();
        // Rows in the file's vertex order, whatever order the surface keeps them in.
        let order = s.vertices_in_file_order();
        let d = PyDict::new(py);
        d.set_item(
            "positions",
            vec3_array(py, &in_order(&order, s.positions())),
        )?;
        d.set_item(
            "normals",
            columns_array(py, &columns_in_order(&order, &c.n)),
        )?;
        d.set_item("curv1", PyArray1::from_vec(py, in_order(&order, c.curv1())))?;
        d.set_item("curv2", PyArray1::from_vec(py, in_order(&order, c.curv2())))?;
        d.set_item("pdir1", columns_array(py, &columns_in_order(&order, &c.d1)))?;
        d.set_item(
            "pdir2",
            columns_array(py, &columns_in_order(&order, &c.pdir2_columns())),
        )?;
        d.set_item("dcurv", columns_array(py, &columns_in_order(&order, &c.c)))?;
        Ok(d)
    }

    /// Every object-space line segment of one view, without visibility, exactly as
    /// ``linedraw lines --eye X,Y,Z`` prints them (a 60° perspective camera from ``eye``,
    /// default rtsc's 5 radii along +z, at the bounding-sphere centre or ``target``, with
    /// ``up`` = +y).
    ///
    /// ``camera`` (a dict of ``linedraw.cameras``) gives ``eye``, ``target`` and ``up`` instead.
    /// ``options`` are the command line's line flags by name (``lines="c,sc"`` or a list,
    /// ``sug_thresh=0.02``, ``theta_c``, ``fade``, ...). Returns a dict of numpy arrays:
    /// ``type`` (names), ``type_id`` (uint8), ``p0``, ``p1`` (float32 ``(k, 3)``), ``alpha``
    /// (float32 ``(k, 2)``), ``face`` (uint32), ``edge`` (int64 ``(k, 2)``, -1 where an end lies
    /// inside its face). Raises ``ParamError`` for an unknown or bad option, ``ViewError`` for
    /// a degenerate camera.
    #[pyo3(signature = (eye = None, target = None, up = None, camera = None, **options))]
    fn lines<'py>(
        &self,
        py: Python<'py>,
        eye: Option<[f32; 3]>,
        target: Option<[f32; 3]>,
        up: Option<[f32; 3]>,
        camera: Option<&Bound<'py, PyAny>>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (eye, target, up) = match camera {
            Some(c) => {
                let c = CameraArg::read(c)?;
                (Some(c.eye), Some(c.target), Some(c.up))
            }
            None => (eye, target, up),
        };
        let settings = settings_from(&option_pairs(options)?)?;
        let cam = lines_camera(
            &self.surf,
            vec3_arg("eye", eye)?,
            vec3_arg("target", target)?,
            vec3_arg("up", up)?,
        )?;
        let surf = &self.surf;
        let segs = py.detach(|| {
            let view = View::from_camera(&cam, surf.bsphere().center, settings.light);
            extract(surf, &view, &settings)
        });
        segments_dict(py, &segs)
    }

    /// One drawing, as ``linedraw render`` makes it with the same flags: ``format`` ``"png"``,
    /// ``"svg"`` or ``"pdf"`` gives the file's bytes; ``"rgba"`` gives the PNG's pixels as a
    /// uint8 array of shape ``(h, w, 4)`` (alpha 255).
    ///
    /// ``camera`` (a dict of ``linedraw.cameras``) gives the size, eye, target, up, field of
    /// view and projection instead of the keywords. ``size`` is ``(width, height)`` in pixels; ``eye``, ``target``, ``up``, ``fov``
    /// (degrees, default: the bounding sphere fits) and ``ortho`` place the camera as the
    /// command line's flags do; ``hidden`` (``"none"``, ``"dashed"``, ``"show"``), ``shading``
    /// (``"none"``, ``"gray"``, ``"toon"``, ``"gooch"``) and the other ``options`` are the
    /// command line's render flags by name. The GIL is released while drawing.
    #[pyo3(signature = (format = "png", size = (1440, 900), eye = None, target = None, up = None, camera = None, **options))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        format: &str,
        size: (u32, u32),
        eye: Option<[f32; 3]>,
        target: Option<[f32; 3]>,
        up: Option<[f32; 3]>,
        camera: Option<&Bound<'py, PyAny>>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let camera = camera.map(CameraArg::read).transpose()?;
        let (size, eye, target, up) = match &camera {
            Some(c) => (c.size, Some(c.eye), Some(c.target), Some(c.up)),
            None => (size, eye, target, up),
        };
        let (image_format, rgba) = match format {
            "png" => (ImageFormat::Png, false),
            "rgba" => (ImageFormat::Png, true),
            "svg" => (ImageFormat::Svg, false),
            "pdf" => (ImageFormat::Pdf, false),
            _ => {
                return Err(param_error(format!(
                    "format must be \"png\", \"svg\", \"pdf\" or \"rgba\", got \"{format}\""
                )));
            }
        };
        let mut pairs = vec![
            ("size".to_string(), format!("{}x{}", size.0, size.1)),
            (
                "format".to_string(),
                if rgba { "png" } else { format }.to_string(),
            ),
        ];
        if let Some(c) = &camera {
            pairs.push(("fov".into(), c.fov_y_deg.to_string()));
            pairs.push(("ortho".into(), c.ortho.to_string()));
        }
        pairs.extend(option_pairs(options)?);
        let settings = settings_from(&pairs)?;
        let cam = render_camera(
            &self.surf,
            vec3_arg("eye", eye)?,
            vec3_arg("target", target)?,
            vec3_arg("up", up)?,
            settings.fov_y_deg,
            settings.ortho,
            settings.size,
        )?;
        let surf = &self.surf;
        let out = py.detach(|| draw(surf, &cam, &settings, image_format, rgba))?;
        match out {
            Drawn::Bytes(b) => Ok(PyBytes::new(py, &b).into_any()),
            Drawn::Rgba(px, w, h) => Ok(PyArray1::from_vec(py, px)
                .reshape([h as usize, w as usize, 4])?
                .cast_into::<PyArray3<u8>>()?
                .into_any()),
        }
    }

    /// Jupyter's inline drawing: the default view as SVG, 720x450.
    fn _repr_svg_(&self, py: Python<'_>) -> PyResult<String> {
        let settings = Settings::DEFAULT;
        let cam = render_camera(&self.surf, None, None, None, None, false, (720, 450))?;
        let surf = &self.surf;
        match py.detach(|| draw(surf, &cam, &settings, ImageFormat::Svg, false))? {
            Drawn::Bytes(b) => Ok(String::from_utf8_lossy(&b).into_owned()),
            Drawn::Rgba(..) => unreachable!("SVG is bytes"),
        }
    }

    /// Jupyter's inline drawing as PNG (where SVG is not shown): the default view, 720x450.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let settings = Settings::DEFAULT;
        let cam = render_camera(&self.surf, None, None, None, None, false, (720, 450))?;
        let surf = &self.surf;
        match py.detach(|| draw(surf, &cam, &settings, ImageFormat::Png, false))? {
            Drawn::Bytes(b) => Ok(PyBytes::new(py, &b)),
            Drawn::Rgba(..) => unreachable!("PNG is bytes"),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "<linedraw.Surface '{}': {} vertices, {} faces, feature size {}>",
            self.name,
            self.surf.vertex_count(),
            self.surf.face_count(),
            self.surf.feature_size()
        )
    }
}

/// A camera given as a dict (``linedraw.cameras``' and the index rows' keys).
struct CameraArg {
    eye: [f32; 3],
    target: [f32; 3],
    up: [f32; 3],
    fov_y_deg: f32,
    ortho: bool,
    size: (u32, u32),
}

impl CameraArg {
    fn read(c: &Bound<'_, PyAny>) -> PyResult<CameraArg> {
        let get = |k: &str| {
            c.get_item(k)
                .map_err(|_| crate::errors::view_error(format!("camera: no '{k}'")))
        };
        let vec3 = |k: &str| -> PyResult<[f32; 3]> {
            let v: Vec<f32> = get(k)?.extract()?;
            <[f32; 3]>::try_from(v)
                .map_err(|_| crate::errors::view_error(format!("camera: '{k}' needs 3 numbers")))
        };
        Ok(CameraArg {
            eye: vec3("eye")?,
            target: vec3("target")?,
            up: vec3("up")?,
            fov_y_deg: get("fov_y_deg")?.extract()?,
            ortho: get("ortho")?.extract()?,
            size: (get("width")?.extract()?, get("height")?.extract()?),
        })
    }
}

/// A drawing: a file's bytes, or RGBA pixels with their width and height.
enum Drawn {
    Bytes(Vec<u8>),
    Rgba(Vec<u8>, u32, u32),
}

/// Extracts and draws one view (the CPU path of `linedraw render`).
fn draw(
    surf: &Surface,
    cam: &Camera,
    s: &Settings,
    format: ImageFormat,
    rgba: bool,
) -> PyResult<Drawn> {
    let opts = s.draw_options().map_err(|e| param_error(e.to_string()))?;
    let view = View::from_camera(cam, surf.bsphere().center, s.light);
    let segs = extract(surf, &view, s);
    if rgba {
        let sref = linedraw_core::raster::SurfaceRef::of(surf);
        let (w, h) = linedraw_core::raster::image_size(cam);
        let rgb = linedraw_core::raster::render_rgb(&sref, &segs, cam, &opts);
        let px = rgb
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        return Ok(Drawn::Rgba(px, w, h));
    }
    let out = export_image(surf, &segs, cam, &opts, &s.vector, format).map_err(|e| match e {
        ExportError::QiNeedsExact => {
            param_error("qi needs exact visibility (vector output with visibility=\"exact\")")
        }
        e @ ExportError::VisibilityTooBig { .. } => {
            pyo3::exceptions::PyMemoryError::new_err(e.to_string())
        }
        e => param_error(e.to_string()),
    })?;
    Ok(Drawn::Bytes(out.bytes))
}

/// The segments as a dict of numpy arrays (see [`PySurface::lines`]).
fn segments_dict<'py>(py: Python<'py>, segs: &[Segment]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let names: Vec<&str> = segs.iter().map(|g| g.kind.short_name()).collect();
    let np = py.import("numpy")?;
    d.set_item(
        "type",
        np.call_method1("array", (names, np.getattr("str_")?))?,
    )?;
    let ids: Vec<u8> = segs.iter().map(|g| g.kind as u8).collect();
    d.set_item("type_id", PyArray1::from_vec(py, ids))?;
    let p0: Vec<[f32; 3]> = segs.iter().map(|g| g.p[0].to_array()).collect();
    let p1: Vec<[f32; 3]> = segs.iter().map(|g| g.p[1].to_array()).collect();
    d.set_item("p0", rows_array(py, &p0))?;
    d.set_item("p1", rows_array(py, &p1))?;
    let alpha: Vec<[f32; 2]> = segs.iter().map(|g| g.alpha).collect();
    d.set_item("alpha", rows_array(py, &alpha))?;
    let face: Vec<u32> = segs.iter().map(|g| g.face).collect();
    d.set_item("face", PyArray1::from_vec(py, face))?;
    let edge: Vec<[i64; 2]> = segs
        .iter()
        .map(|g| g.edge.map(|e| if e == NO_EDGE { -1 } else { i64::from(e) }))
        .collect();
    d.set_item("edge", rows_array(py, &edge))?;
    Ok(d)
}

/// The short names of every line type, in type-id order (``type_id`` indexes this list).
#[pyfunction]
pub fn line_type_names() -> Vec<&'static str> {
    LineType::ALL.iter().map(|t| t.short_name()).collect()
}

/// The per-vertex `values` of a surface in the file's vertex order (`order`:
/// [`Surface::vertices_in_file_order`](linedraw_core::Surface::vertices_in_file_order)).
fn in_order<T: Copy>(order: &[u32], values: &[T]) -> Vec<T> {
    order.iter().map(|&v| values[v as usize]).collect()
}

/// [`in_order`] of each column.
fn columns_in_order<const K: usize>(order: &[u32], columns: &[Vec<f32>; K]) -> [Vec<f32>; K] {
    columns.each_ref().map(|c| in_order(order, c))
}
