//! The one markdown table writer of the lab's documents (BENCHMARKS.md's
//! section, `bench.md`, RESULTS.md): a header, its rule, then a line per row,
//! each cell written as given (nothing escaped) between `| ` and ` |`.

use std::fmt;

/// How a column is aligned, as its cell of the rule says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// `---`: the renderer's default (left).
    Default,
    /// `---:`: right, for numbers.
    Right,
}

impl Align {
    /// The column's cell of the rule under the header.
    fn rule(self) -> &'static str {
        match self {
            Align::Default => "---",
            Align::Right => "---:",
        }
    }
}

/// A markdown table: every line, the last included, ends in `\n`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    header: Vec<String>,
    align: Vec<Align>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column names, every column [`Align::Default`].
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Table {
        let header: Vec<String> = header.into_iter().map(Into::into).collect();
        let align = vec![Align::Default; header.len()];
        Table { header, align, rows: Vec::new() }
    }

    /// Sets the alignment of every column, one per column name.
    pub fn align(mut self, align: &[Align]) -> Table {
        assert_eq!(align.len(), self.header.len(), "an alignment per column of {:?}", self.header);
        self.align = align.to_vec();
        self
    }

    /// Every column aligned right.
    pub fn right_aligned(self) -> Table {
        let n = self.header.len();
        self.align(&vec![Align::Right; n])
    }

    /// Adds a row, a cell per column.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) -> &mut Table {
        let cells: Vec<String> = cells.into_iter().map(Into::into).collect();
        assert_eq!(cells.len(), self.header.len(), "a cell per column of {:?}: {cells:?}", self.header);
        self.rows.push(cells);
        self
    }

    /// The table's text: header, rule, rows.
    pub fn render(&self) -> String {
        self.to_string()
    }
}

/// One line of cells: `| a | b |`.
fn line(f: &mut fmt::Formatter<'_>, cells: &[impl AsRef<str>]) -> fmt::Result {
    f.write_str("|")?;
    for c in cells {
        write!(f, " {} |", c.as_ref())?;
    }
    f.write_str("\n")
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        line(f, &self.header)?;
        line(f, &self.align.iter().map(|a| a.rule()).collect::<Vec<_>>())?;
        for r in &self.rows {
            line(f, r)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_rule_and_rows_each_end_their_line() {
        let mut t = Table::new(["policy", "group"]);
        t.row(["paper", "all"]).row(vec!["cone".to_string(), "circle".to_string()]);
        assert_eq!(t.render(), "| policy | group |\n| --- | --- |\n| paper | all |\n| cone | circle |\n");
        assert_eq!(t.to_string(), t.render());
    }

    #[test]
    fn a_table_without_rows_is_its_header_and_rule() {
        assert_eq!(Table::new(["a"]).render(), "| a |\n| --- |\n");
    }

    #[test]
    fn columns_align_as_asked() {
        let t = Table::new(["N", "tick", "rate"]).align(&[Align::Right, Align::Default, Align::Right]);
        assert_eq!(t.render(), "| N | tick | rate |\n| ---: | --- | ---: |\n");
        let t = Table::new(["N", "rate"]).right_aligned();
        assert_eq!(t.render(), "| N | rate |\n| ---: | ---: |\n");
    }

    #[test]
    fn cells_are_written_as_given() {
        // An empty cell keeps its two spaces; a `|` in a cell is not escaped.
        let mut t = Table::new(["a", "b"]);
        t.row(["", "x | y"]);
        assert_eq!(t.render(), "| a | b |\n| --- | --- |\n|  | x | y |\n");
    }

    #[test]
    #[should_panic(expected = "a cell per column")]
    fn a_row_of_the_wrong_width_is_refused() {
        Table::new(["a", "b"]).row(["only one"]);
    }
}
