//! Wind (docs/model.md section 11).
