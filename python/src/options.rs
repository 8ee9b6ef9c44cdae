//! Keyword options → the command line's settings.
//!
//! Python keywords carry the command line's flag names (`sug_thresh`, `lines`, `theta_c`,
//! `hidden`, ...); each value is written as on the command line (`True` → `true`, a list →
//! comma separated, a size → `WxH`) and handed to the settings' own parser, so that the names,
//! the defaults and the validation are the CLI's.

use crate::errors::param_error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

pub(crate) use stand_in::Settings;

/// A keyword's value as the command line would write it.
pub(crate) fn value_string(key: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.cast::<pyo3::types::PyBool>() {
        return Ok(if b.is_true() { "true" } else { "false" }.into());
    }
    if let Ok(s) = v.cast::<PyString>() {
        return s.extract::<String>();
    }
    if v.cast::<PyList>().is_ok() || v.cast::<PyTuple>().is_ok() || is_ndarray(v) {
        let sep = if key == "size" { "x" } else { "," };
        let parts: PyResult<Vec<String>> = v.try_iter()?.map(|x| value_string(key, &x?)).collect();
        return Ok(parts?.join(sep));
    }
    if v.is_none() {
        return Err(param_error(format!(
            "option {key}: None is not a value (leave the keyword out for the default)"
        )));
    }
    // Numbers (Python's or numpy's): their shortest round-trip text, as typed on a command line.
    if v.hasattr("__index__")? || v.hasattr("__float__")? {
        return v.str()?.extract::<String>();
    }
    Err(param_error(format!(
        "option {key}: cannot use a value of type {}",
        v.get_type().name()?
    )))
}

fn is_ndarray(v: &Bound<'_, PyAny>) -> bool {
    v.cast::<numpy::PyUntypedArray>().is_ok()
}

/// The settings with every keyword of `options` applied (names with `_` or `-`), validated.
pub(crate) fn settings_from(base: Settings, pairs: &[(String, String)]) -> PyResult<Settings> {
    let mut s = base;
    for (k, v) in pairs {
        s.set(k, v).map_err(|e| param_error(e.to_string()))?;
    }
    s.validate().map_err(|e| param_error(e.to_string()))?;
    Ok(s)
}

/// The `(key, value)` text pairs of a keyword dict, in its order.
pub(crate) fn option_pairs(options: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, String)>> {
    let mut out = Vec::new();
    if let Some(d) = options {
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let val = value_string(&key, &v)?;
            out.push((key, val));
        }
    }
    Ok(out)
}

mod stand_in {
    //! Until `linedraw-batch` lands: the few options the tests use.
    use linedraw_core::export::VectorSettings;
    use linedraw_core::extract::ExtractParams;
    use linedraw_core::raster::{DrawOptions, HiddenLines, Shading};
    use linedraw_core::view::FieldParams;
    use linedraw_core::{Light, LineType};

    /// The settings of one drawing.
    #[derive(Clone, Debug)]
    pub(crate) struct Settings {
        pub(crate) fields: FieldParams,
        pub(crate) extract: ExtractParams,
        pub(crate) light: Light,
        pub(crate) draw: DrawOptions,
        pub(crate) vector: VectorSettings,
        pub(crate) size: (u32, u32),
    }

    impl Settings {
        pub(crate) fn default_settings() -> Self {
            Settings {
                fields: FieldParams::default(),
                extract: ExtractParams::DEFAULT,
                light: Light::default(),
                draw: DrawOptions::default(),
                vector: VectorSettings::DEFAULT,
                size: (1440, 900),
            }
        }

        pub(crate) fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
            let f = || {
                value
                    .parse::<f32>()
                    .map_err(|e| format!("{key}: '{value}': {e}"))
            };
            match key.replace('-', "_").as_str() {
                "lines" | "types" => {
                    let mut set = linedraw_core::LineSet::default();
                    for t in value.split(',') {
                        let k = LineType::parse(t.trim())
                            .ok_or_else(|| format!("unknown line type '{t}'"))?;
                        set.set(k, true);
                    }
                    self.extract.lines = set;
                }
                "sug_thresh" => self.fields.sug_thresh = f()?,
                "fade" => self.extract.fade = f()?,
                "theta_c" => self.extract.theta_c_deg = f()?,
                "td" => self.fields.td = f()?,
                "hidden" => {
                    self.draw.hidden = match value {
                        "none" => HiddenLines::None,
                        "dashed" => HiddenLines::Dashed,
                        "show" => HiddenLines::Show,
                        _ => return Err(format!("hidden: unknown value '{value}'")),
                    }
                }
                "shading" => {
                    self.draw.shading = match value {
                        "none" => Shading::None,
                        "gray" => Shading::Gray,
                        "toon" => Shading::Toon,
                        "gooch" => Shading::Gooch,
                        _ => return Err(format!("shading: unknown value '{value}'")),
                    }
                }
                "size" => {
                    let (w, h) = value
                        .split_once('x')
                        .ok_or_else(|| format!("size: expected WxH, got '{value}'"))?;
                    self.size = (
                        w.parse().map_err(|e| format!("size: {e}"))?,
                        h.parse().map_err(|e| format!("size: {e}"))?,
                    );
                }
                _ => return Err(format!("unknown option '{key}'")),
            }
            Ok(())
        }

        pub(crate) fn validate(&self) -> Result<(), String> {
            linedraw_core::params::validate(&self.fields, &self.extract, self.light.dir)
                .map_err(|e| e.to_string())
        }
    }
}
