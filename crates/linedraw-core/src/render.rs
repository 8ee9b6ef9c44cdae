//! Drawing segments into images: depth-buffer hidden-line removal, PNG and SVG output.
