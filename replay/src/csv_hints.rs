//! Wording for CSV problems in messages: a header quoted without flooding the terminal, and a
//! hint when a file is not comma-separated or not UTF-8 (what a spreadsheet program may save).

/// A header row quoted in a message: the fields joined by commas, cut after 200 characters
/// (with the total length) so that a one-line file of megabytes does not flood the terminal.
pub fn quote_header<S: AsRef<str>>(fields: &[S]) -> String {
    const MAX_CHARS: usize = 200;
    let joined = fields.iter().map(AsRef::as_ref).collect::<Vec<_>>().join(",");
    let n = joined.chars().count();
    if n <= MAX_CHARS {
        return joined;
    }
    let cut: String = joined.chars().take(MAX_CHARS).collect();
    format!("{cut}... ({} fields, {n} characters)", fields.len())
}

/// A hint for a header that holds one field with `;` or a tab in it: the file is separated by
/// something other than commas (a spreadsheet's "CSV" in a locale with decimal commas). Empty
/// otherwise.
pub fn separator_hint<S: AsRef<str>>(fields: &[S]) -> &'static str {
    match fields {
        [one] if one.as_ref().contains(';') => {
            "; the file looks semicolon-separated: save it as comma-separated CSV, with decimal points"
        }
        [one] if one.as_ref().contains('\t') => "; the file looks tab-separated: save it as comma-separated CSV",
        _ => "",
    }
}

/// The message for a file that is not UTF-8 text.
pub const NOT_UTF8: &str =
    "the file is not valid UTF-8 text (save it as UTF-8 CSV; UTF-16 \"Unicode text\" is not read)";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_headers_are_cut_and_separators_named() {
        assert_eq!(quote_header(&["time", "phi"]), "time,phi");
        let long: Vec<String> = (0..100).map(|i| format!("column{i}")).collect();
        let q = quote_header(&long);
        assert!(q.starts_with("column0,column1,") && q.ends_with("... (100 fields, 889 characters)"), "{q}");
        assert!(separator_hint(&["Time;Fx;Fy"]).contains("semicolon-separated"));
        assert!(separator_hint(&["Time\tFx"]).contains("tab-separated"));
        assert_eq!(separator_hint(&["Time", "Fx"]), "");
    }
}
