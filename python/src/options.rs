//! Keyword options → the command line's settings.
//!
//! Python keywords carry the command line's flag names (`sug_thresh`, `lines`, `theta_c`,
//! `hidden`, ...); each value is written as on the command line (`True` → `true`, a list →
//! comma separated, a size → `WxH`) and handed to the settings' own parser, so that the names,
//! the defaults and the validation are the CLI's.

use crate::errors::param_error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

pub(crate) use linedraw_batch::Settings;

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

/// [`Settings::DEFAULT`] with every pair applied ([`Settings::set`]: names with `_` or `-`,
/// values as on the command line), validated; errors are `ParamError`s naming the option.
pub(crate) fn settings_from(pairs: &[(String, String)]) -> PyResult<Settings> {
    let mut s = Settings::DEFAULT;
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
