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

/// The 1-based line of byte offset `byte` in `text`, counting `\n`, `\r\n` and a lone `\r` (old
/// Mac exports) as line ends. The `csv` crate's own line count is one short after every `\r\n`
/// and never advances on a lone `\r`; its byte offsets are exact. For many offsets in one text,
/// use a [`LineCounter`].
pub fn line_at(text: &[u8], byte: u64) -> u64 {
    LineCounter::new(text).line_at(byte)
}

/// [`line_at`] for increasing offsets in one text (the records of a CSV file, in order): each
/// call scans on from the previous offset, so a whole file costs one pass.
pub struct LineCounter<'a> {
    text: &'a [u8],
    /// Bytes before this offset have been counted...
    pos: usize,
    /// ...and hold this many line ends.
    ends: u64,
}

impl<'a> LineCounter<'a> {
    /// A counter at the start of `text`.
    pub fn new(text: &'a [u8]) -> Self {
        LineCounter { text, pos: 0, ends: 0 }
    }

    /// The 1-based line of byte offset `byte` (an offset before the previous one restarts the scan).
    pub fn line_at(&mut self, byte: u64) -> u64 {
        let end = (byte as usize).min(self.text.len());
        if end < self.pos {
            (self.pos, self.ends) = (0, 0);
        }
        let t = self.text;
        // A `\r\n` counts once, at its `\r` (the crate's offset of a record after one points at the `\n`).
        self.ends += (self.pos..end)
            .filter(|&i| t[i] == b'\r' || (t[i] == b'\n' && (i == 0 || t[i - 1] != b'\r')))
            .count() as u64;
        self.pos = end;
        self.ends + 1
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

    #[test]
    fn lines_are_counted_for_every_line_ending() {
        for text in ["h,x\n1,2\n3,4\n", "h,x\r\n1,2\r\n3,4\r\n", "h,x\r1,2\r3,4\r"] {
            let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
            let lines: Vec<u64> =
                r.records().map(|rec| line_at(text.as_bytes(), rec.unwrap().position().unwrap().byte())).collect();
            assert_eq!(lines, [2, 3], "{text:?}");
        }
        assert_eq!(line_at(b"a\r\nb", 100), 2);
        // One counter scanning on gives every line, and restarts for an earlier offset.
        let text = b"a\nb\r\nc\rd\n";
        let mut c = LineCounter::new(text);
        let lines: Vec<u64> = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 3, 0, 9].map(|b| c.line_at(b)).to_vec();
        assert_eq!(lines, [1, 1, 2, 2, 3, 3, 3, 4, 4, 5, 5, 2, 1, 5]);
    }
}
