//! The CSV files a run or sweep writes, read with errors that name the file, line and column.
use std::path::{Path, PathBuf};

use crate::PlotError;

/// The records of a CSV text (RFC 4180 quoting: a quoted field may hold commas, quotes as
/// `""` and line breaks), each with the 1-based line it starts on; blank lines are skipped.
fn records(path: &Path, text: &str) -> Result<Vec<(usize, Vec<String>)>, PlotError> {
    let mut out = Vec::new();
    let (mut fields, mut field) = (Vec::new(), String::new());
    let (mut line, mut start, mut quoted, mut after_quote) = (1, 1, false, false);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => (quoted, after_quote) = (false, true),
            (true, c) => {
                line += usize::from(c == '\n');
                field.push(c);
            }
            (false, '"') if field.is_empty() && !after_quote => quoted = true,
            (false, ',') => {
                fields.push(std::mem::take(&mut field));
                after_quote = false;
            }
            (false, '\n') => {
                fields.push(std::mem::take(&mut field));
                if fields.len() > 1 || !fields[0].trim().is_empty() || after_quote {
                    out.push((start, std::mem::take(&mut fields)));
                }
                fields.clear();
                after_quote = false;
                line += 1;
                start = line;
            }
            (false, '\r') if chars.peek() == Some(&'\n') => {}
            (false, c) if after_quote => {
                return Err(PlotError::Line {
                    path: path.to_path_buf(),
                    line,
                    reason: format!("`{c}` after a closing quote"),
                })
            }
            (false, c) => field.push(c),
        }
    }
    if quoted {
        return Err(PlotError::Line {
            path: path.to_path_buf(),
            line: start,
            reason: "a quoted field is never closed".into(),
        });
    }
    fields.push(field);
    if fields.len() > 1 || !fields[0].trim().is_empty() || after_quote {
        out.push((start, fields));
    }
    Ok(out)
}

/// Reads `path` as text, with its records; an empty file or one without a header is an error.
fn read_records(path: &Path) -> Result<Vec<(usize, Vec<String>)>, PlotError> {
    let bytes =
        std::fs::read(path).map_err(|e| PlotError::file(path, format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        PlotError::file(
            path,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })?;
    let records = records(path, &text)?;
    let Some((line, header)) = records.first() else {
        return Err(PlotError::file(path, "empty: no header line"));
    };
    if let Some(i) = header.iter().position(|h| h.trim().is_empty()) {
        return Err(PlotError::Line {
            path: path.to_path_buf(),
            line: *line,
            reason: format!("header column {} has no name", i + 1),
        });
    }
    for (line, fields) in &records[1..] {
        if fields.len() != header.len() {
            return Err(PlotError::Line {
                path: path.to_path_buf(),
                line: *line,
                reason: format!("{} fields, the header has {}", fields.len(), header.len()),
            });
        }
    }
    Ok(records)
}

/// A CSV file of numbers under a header line (`energy.csv`, `walls.csv`, `plate.csv`...).
#[derive(Debug, Clone)]
pub struct Table {
    /// The file read.
    pub path: PathBuf,
    /// Column names.
    pub header: Vec<String>,
    /// One row per data line, one value per column.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Reads `path`: a header, then rows of as many numbers; a field that is not a number is
    /// an error naming its line and column.
    pub fn read(path: &Path) -> Result<Table, PlotError> {
        let mut records = read_records(path)?.into_iter();
        let (_, header) = records.next().expect("read_records checks the header");
        let header: Vec<String> = header.into_iter().map(|h| h.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (line, fields) in records {
            let row = fields
                .iter()
                .zip(&header)
                .map(|(f, column)| {
                    f.trim().parse::<f64>().map_err(|_| PlotError::Line {
                        path: path.to_path_buf(),
                        line,
                        reason: format!("column `{column}`: `{}` is not a number", f.trim()),
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// The values of column `name`, if the header has it.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// The values of column `name`, or an error naming the file and the column.
    pub fn require(&self, name: &str) -> Result<Vec<f64>, PlotError> {
        self.column(name)
            .ok_or_else(|| PlotError::file(&self.path, format!("no column `{name}` in the header")))
    }
}

/// `sweep.csv`: the swept paths (the columns before `directory`), then `directory`, `status`,
/// the headline numbers and `error`.
#[derive(Debug, Clone)]
pub struct SweepTable {
    /// The swept paths (`pairs[0].restitution`).
    pub axes: Vec<String>,
    /// The headline columns (the numbers of each run's `summary.json`).
    pub numbers: Vec<String>,
    /// Per run: its swept values (as written) and its headline numbers (`None` where empty,
    /// e.g. a failed run).
    pub runs: Vec<(Vec<String>, Vec<Option<f64>>)>,
}

impl SweepTable {
    /// Reads `sweep.csv` at `path`.
    pub fn read(path: &Path) -> Result<SweepTable, PlotError> {
        let mut records = read_records(path)?.into_iter();
        let (line, header) = records.next().expect("read_records checks the header");
        let located = |line: usize, reason: String| PlotError::Line {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let directory = header
            .iter()
            .position(|h| h == "directory")
            .ok_or_else(|| located(line, "no `directory` column: not a tephra sweep.csv".into()))?;
        if header.get(directory + 1).map(String::as_str) != Some("status")
            || header.last().map(String::as_str) != Some("error")
        {
            return Err(located(
                line,
                "expected `directory,status,...,error` after the swept paths".into(),
            ));
        }
        let numbers = header[directory + 2..header.len() - 1].to_vec();
        let mut runs = Vec::new();
        for (line, fields) in records {
            let values = fields[directory + 2..fields.len() - 1]
                .iter()
                .zip(&numbers)
                .map(|(f, column)| match f.trim() {
                    "" => Ok(None),
                    f => f.parse::<f64>().map(Some).map_err(|_| {
                        located(line, format!("column `{column}`: `{f}` is not a number"))
                    }),
                })
                .collect::<Result<Vec<_>, _>>()?;
            runs.push((fields[..directory].to_vec(), values));
        }
        Ok(SweepTable {
            axes: header[..directory].to_vec(),
            numbers,
            runs,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_keep_commas_quotes_and_line_breaks() {
        let text = "a,b\n1,\"x, \"\"y\"\"\nz\"\n\n2,3\n";
        let r = records(Path::new("t.csv"), text).unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r[1], (2, vec!["1".to_string(), "x, \"y\"\nz".to_string()]));
        assert_eq!(r[2].0, 5);
        let open = records(Path::new("t.csv"), "a\n\"never closed\n").unwrap_err();
        assert_eq!(open.to_string(), "t.csv:2: a quoted field is never closed");
    }
}
