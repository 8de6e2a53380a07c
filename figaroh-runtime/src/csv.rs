//! Reading recorded signals from CSV files: a header line of column names, then one
//! line of numbers per sample, separated by commas. Columns are picked by name; every
//! problem (a missing column, a short line, a value that is not a number, a NaN) is an
//! error naming the file, the line and the column.

use crate::{Error, ErrorKind};
use std::path::Path;

/// Columns read from a CSV file.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Table {
    /// One `Vec` per requested name, one value per data line.
    pub columns: Vec<Vec<f64>>,
    /// The 1-based line number of every data line.
    pub lines: Vec<u32>,
}

/// Reads the columns `names` of the CSV file `path`: one `Vec` per name (in the order
/// of `names`), one value per data line. Blank lines are skipped.
pub(crate) fn read_columns(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>, Error> {
    Ok(read_table(path, names)?.columns)
}

/// [`read_columns`], with the line number of every data line.
pub(crate) fn read_table(path: &Path, names: &[String]) -> Result<Table, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::in_file(path, format!("cannot read: {e}")))?;
    parse_table(path, &text, names)
}

/// [`read_columns`] on the contents `text` of `path`.
pub(crate) fn parse_columns(
    path: &Path,
    text: &str,
    names: &[String],
) -> Result<Vec<Vec<f64>>, Error> {
    Ok(parse_table(path, text, names)?.columns)
}

/// [`read_table`] on the contents `text` of `path`. The `csv` crate splits the
/// records (quoted fields, a UTF-8 byte-order mark, CRLF line ends, blank lines) and
/// gives each record's line, so errors keep naming the file, the line and the column.
pub(crate) fn parse_table(path: &Path, text: &str, names: &[String]) -> Result<Table, Error> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    // The line from the record's byte offset (the crate's own line count is off by one
    // after CRLF line ends), counted on from the previous record's: records come in
    // order, so the whole text is scanned once.
    let t = text.as_bytes();
    let last = std::cell::Cell::new((0usize, 1u32));
    let line_at = |byte: u64| {
        let mut b = (byte as usize).min(t.len());
        // After CRLF the crate's offset is that of the '\n' ending the previous record.
        while b < t.len() && (t[b] == b'\n' || t[b] == b'\r') {
            b += 1;
        }
        let (from, line) = last.get();
        let line = if b >= from {
            line + t[from..b].iter().filter(|&&c| c == b'\n').count() as u32
        } else {
            t[..b].iter().filter(|&&c| c == b'\n').count() as u32 + 1
        };
        last.set((b, line));
        line
    };
    let line_of = |r: &csv::StringRecord| r.position().map_or(0, |p| line_at(p.byte()));
    let syntax = |e: csv::Error| {
        let err =
            Error::new(ErrorKind::Syntax(format!("not a valid CSV record: {e}"))).with_file(path);
        match e.position() {
            Some(p) => err.with_line(line_at(p.byte())),
            None => err,
        }
    };
    // Lines of white space only are blank lines too.
    let mut records = reader
        .records()
        .filter(|r| !matches!(r, Ok(r) if r.iter().all(str::is_empty)));
    let header = match records.next() {
        None => {
            return Err(Error::in_file(
                path,
                "is empty: expected a header line of column names",
            ))
        }
        Some(r) => r.map_err(syntax)?,
    };
    let header_line = line_of(&header);
    let mut index = Vec::with_capacity(names.len());
    for name in names {
        match header.iter().position(|h| h == name) {
            Some(i) => index.push(i),
            None => {
                return Err(Error::at_line(
                    path,
                    header_line,
                    format!(
                        "no column '{name}' (the header has: {})",
                        header.iter().collect::<Vec<_>>().join(", ")
                    ),
                ))
            }
        }
    }
    let width = header.len();
    let mut cols: Vec<Vec<f64>> = names.iter().map(|_| Vec::new()).collect();
    let mut line_numbers = Vec::new();
    for record in records {
        let record = record.map_err(syntax)?;
        let line_no = line_of(&record);
        if record.len() != width {
            return Err(Error::at_line(
                path,
                line_no,
                format!(
                    "{} values, but the header has {width} columns",
                    record.len()
                ),
            ));
        }
        for (k, &c) in index.iter().enumerate() {
            let s = &record[c];
            let v: f64 = s.parse().map_err(|_| {
                Error::at_line(
                    path,
                    line_no,
                    format!("column '{}': '{s}' is not a number", names[k]),
                )
            })?;
            if !v.is_finite() {
                return Err(Error::at_line(
                    path,
                    line_no,
                    format!("column '{}' is {s}; values must be finite", names[k]),
                ));
            }
            cols[k].push(v);
        }
        line_numbers.push(line_no);
    }
    if cols.first().is_some_and(|c| c.is_empty()) {
        return Err(Error::in_file(path, "has a header but no data line"));
    }
    Ok(Table {
        columns: cols,
        lines: line_numbers,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn picks_columns_by_name() {
        let t = "a, b ,c\n1,2,3\n\n4,5e-1,-6\n";
        let c = parse_columns(Path::new("x.csv"), t, &names(&["c", "a"])).unwrap();
        assert_eq!(c, vec![vec![3.0, -6.0], vec![1.0, 4.0]]);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let p = Path::new("x.csv");
        let e = parse_columns(p, "a,b\n1,2\n", &names(&["z"])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.csv:1: no column 'z' (the header has: a, b)"
        );
        let e = parse_columns(p, "a,b\n1,2\n3,NaN\n", &names(&["b"])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.csv:3: column 'b' is NaN; values must be finite"
        );
        let e = parse_columns(p, "a,b\n1,2\n3\n", &names(&["b"])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.csv:3: 1 values, but the header has 2 columns"
        );
        let e = parse_columns(p, "a,b\n1,x\n", &names(&["b"])).unwrap_err();
        assert_eq!(e.to_string(), "x.csv:2: column 'b': 'x' is not a number");
        let e = parse_columns(p, "a,b\n", &names(&["b"])).unwrap_err();
        assert_eq!(e.to_string(), "x.csv: has a header but no data line");
    }

    #[test]
    fn quoted_fields_bom_and_crlf() {
        let t = "\u{feff}\"time\",\"q, 1\"\r\n0.0,\"1.5\"\r\n   \r\n0.1,2\r\n";
        let tab = parse_table(Path::new("x.csv"), t, &names(&["q, 1", "time"])).unwrap();
        assert_eq!(tab.columns, vec![vec![1.5, 2.0], vec![0.0, 0.1]]);
        assert_eq!(tab.lines, vec![2, 4]);
    }
}
