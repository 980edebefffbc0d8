//! CSV from real instruments: header or none, names or indices, detected delimiters,
//! skipped preambles, scaling, voltages, and errors that name the line and the column.

use std::io::Cursor;

use motordiag_log::csv::{
    detect_delimiter, parse_columns, read_csv, Column, CsvConfig, CsvData, CsvError, CsvReader,
    TimeUnit,
};

/// Three sines and three voltages, `n` rows, `t,ia,ib,ic,va,vb,vc`, joined by `sep`.
fn table(n: usize, sep: &str, header: bool) -> (String, Vec<[f64; 7]>) {
    let mut rows = Vec::new();
    let mut s = String::new();
    if header {
        s.push_str(&["t", "ia", "ib", "ic", "va", "vb", "vc"].join(sep));
        s.push('\n');
    }
    for i in 0..n {
        let t = i as f64 * 1e-4;
        let w = 2.0 * std::f64::consts::PI * 50.0 * t;
        let r = [
            t,
            3.0 * w.sin(),
            3.0 * (w - 2.1).sin(),
            3.0 * (w + 2.1).sin(),
            325.0 * w.cos(),
            325.0 * (w - 2.1).cos(),
            325.0 * (w + 2.1).cos(),
        ];
        let cells: Vec<String> = r.iter().map(|x| x.to_string()).collect();
        s.push_str(&cells.join(sep));
        s.push('\n');
        rows.push(r);
    }
    (s, rows)
}

fn read(text: &str, config: &CsvConfig) -> Result<CsvData, CsvError> {
    read_csv(Cursor::new(text.as_bytes().to_vec()), config)
}

fn cols(s: &str) -> Vec<Column> {
    parse_columns(s).expect("columns")
}

fn assert_currents(d: &CsvData, rows: &[[f64; 7]], scale: f64) {
    assert_eq!(d.ia.len(), rows.len());
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(
            [d.ia[k], d.ib[k], d.ic[k]],
            [r[1] * scale, r[2] * scale, r[3] * scale]
        );
    }
}

#[test]
fn columns_by_name_or_by_index_read_the_same_samples() {
    let (text, rows) = table(50, ",", true);
    let by_name = read(&text, &CsvConfig::default()).expect("names");
    assert_currents(&by_name, &rows, 1.0);
    let by_index = read(
        &text,
        &CsvConfig {
            columns: cols("2,3,4"),
            time_column: Some(Column::Index(1)),
            ..Default::default()
        },
    )
    .expect("indices");
    assert_eq!(
        (&by_index.ia, &by_index.ib, &by_index.ic),
        (&by_name.ia, &by_name.ib, &by_name.ic)
    );
    assert_eq!(
        by_index.columns,
        ["ia", "ib", "ic"],
        "header names reported"
    );
    let t = by_index.time_ns.expect("times");
    assert_eq!(t[10], 1_000_000, "1 ms in ns");
}

#[test]
fn without_a_header_the_columns_are_named_in_order_or_by_index() {
    let (text, rows) = table(20, ",", false);
    // The first three columns are t, ia, ib: names label them in order.
    let d = read(
        &text,
        &CsvConfig {
            has_header: false,
            columns: cols("t,ia,ib"),
            ..Default::default()
        },
    )
    .expect("no header");
    assert_eq!(d.ia.len(), 20);
    assert_eq!(d.ia[5], rows[5][0]);
    assert_eq!(d.ic[5], rows[5][2]);
    // The phase names in another order say which column holds which phase: the file's
    // first three columns are t, ia, ib, so `ic,ia,ib` reads ia from the second.
    let d = read(
        &text,
        &CsvConfig {
            has_header: false,
            columns: cols("ic,ia,ib"),
            ..Default::default()
        },
    )
    .expect("phase names in the file's order");
    assert_eq!(d.ia[5], rows[5][1]);
    assert_eq!(d.ib[5], rows[5][2]);
    assert_eq!(d.ic[5], rows[5][0]);
    assert_eq!(d.columns, ["ia", "ib", "ic"]);
    // A negative number is neither a name nor an index.
    assert!(matches!(
        parse_columns("-1,2,3"),
        Err(CsvError::BadColumn { .. })
    ));
    let d = read(
        &text,
        &CsvConfig {
            has_header: false,
            columns: cols("2,3,4"),
            time_column: Some(Column::Index(1)),
            ..Default::default()
        },
    )
    .expect("indices");
    assert_currents(&d, &rows, 1.0);
    assert_eq!(d.columns, ["column 2", "column 3", "column 4"]);
    // A named time column has nothing to be found in.
    let err = read(
        &text,
        &CsvConfig {
            has_header: false,
            time_column: Some(Column::Name("t".into())),
            ..Default::default()
        },
    )
    .expect_err("named time without header");
    assert!(
        matches!(err, CsvError::TimeColumnNeedsHeader { .. }),
        "{err}"
    );
}

#[test]
fn numeric_first_row_where_a_header_is_expected_suggests_no_header() {
    let (text, _) = table(5, ",", false);
    let err = read(&text, &CsvConfig::default()).expect_err("numbers as header");
    let msg = err.to_string();
    assert!(
        msg.starts_with("line 1 should name the columns but holds numbers"),
        "{msg}"
    );
    assert!(msg.contains("--no-header"), "{msg}");
}

#[test]
fn comma_semicolon_and_tab_are_detected_and_read_alike() {
    let (comma, rows) = table(30, ",", true);
    for sep in [",", ";", "\t"] {
        let (text, _) = table(30, sep, true);
        let mut r =
            CsvReader::new(Cursor::new(text.into_bytes()), &CsvConfig::default()).expect("reader");
        assert_eq!(r.delimiter(), sep.as_bytes()[0]);
        let mut n = 0;
        while let Some(row) = r.next_row().expect("row") {
            assert_eq!(row.currents, [rows[n][1], rows[n][2], rows[n][3]]);
            assert_eq!(row.line, n as u64 + 2);
            n += 1;
        }
        assert_eq!(n, 30);
    }
    assert_eq!(
        detect_delimiter("a;b,c"),
        b';',
        "decimal commas beside semicolons"
    );
    // A given delimiter is used as is: a comma file read with `;` has one column.
    let err = read(
        &comma,
        &CsvConfig {
            delimiter: Some(b';'),
            ..Default::default()
        },
    )
    .expect_err("wrong delimiter");
    assert!(matches!(err, CsvError::MissingColumn { .. }), "{err}");
}

#[test]
fn skipped_instrument_rows_count_in_error_line_numbers() {
    let (text, rows) = table(10, ",", true);
    let preamble = "Model,DL850E\n\"Trigger, mode\",Auto\nSampleRate,10000\n";
    let with = format!("{preamble}{text}");
    let config = CsvConfig {
        skip_rows: 3,
        ..Default::default()
    };
    let d = read(&with, &config).expect("skipped preamble");
    assert_currents(&d, &rows, 1.0);
    // The 4th data row is line 3 + 1 (header) + 4 = 8 of the file.
    let bad = with.replacen(&rows[3][2].to_string(), "x", 1);
    let err = read(&bad, &config).expect_err("text cell");
    assert_eq!(err.to_string(), "line 8, column `ib`: `x` is not a number");
    // Without the skip, the preamble is taken as the header.
    let err = read(&with, &CsvConfig::default()).expect_err("preamble as header");
    assert!(err.to_string().contains("no column `ia`"), "{err}");
}

#[test]
fn scale_converts_currents_to_amperes_and_leaves_voltages() {
    let (text, rows) = table(10, ",", true);
    let d = read(
        &text,
        &CsvConfig {
            columns: cols("ia,ib,ic,va,vb,vc"),
            scale: 10.0,
            ..Default::default()
        },
    )
    .expect("scaled");
    assert_currents(&d, &rows, 10.0);
    let v = d.voltages.expect("voltages");
    assert_eq!(v[2][7], rows[7][6], "voltages as in the file");
    for bad in [0.0, f64::NAN, f64::INFINITY] {
        let err = read(
            &text,
            &CsvConfig {
                scale: bad,
                ..Default::default()
            },
        )
        .expect_err("bad scale");
        assert!(matches!(err, CsvError::BadScale { .. }), "{err}");
    }
    // Three columns: no voltages.
    assert!(read(&text, &CsvConfig::default())
        .expect("read")
        .voltages
        .is_none());
}

#[test]
fn empty_inputs_say_they_are_empty() {
    let cases = [
        ("", CsvConfig::default(), "the CSV is empty"),
        ("\n  \n", CsvConfig::default(), "the CSV is empty"),
        (
            "a\nb\n",
            CsvConfig {
                skip_rows: 5,
                ..Default::default()
            },
            "the CSV is empty after the 5 skipped row(s)",
        ),
        (
            "ia,ib,ic\n",
            CsvConfig::default(),
            "the CSV has a header but no data rows",
        ),
        (
            "",
            CsvConfig {
                has_header: false,
                ..Default::default()
            },
            "the CSV is empty",
        ),
    ];
    for (text, config, want) in cases {
        let err = read(text, &config).expect_err("empty");
        assert_eq!(err.to_string(), want, "{text:?}");
    }
}

#[test]
fn duplicate_columns_are_named() {
    let err = parse_columns("ia,ia,ia").expect_err("duplicate");
    assert_eq!(
        err.to_string(),
        "column `ia` is given twice; each phase needs its own column"
    );
    assert!(parse_columns("2,3,2")
        .expect_err("dup")
        .to_string()
        .contains("`2`"));
    // A name and an index of one column.
    let (text, _) = table(3, ",", true);
    let err = read(
        &text,
        &CsvConfig {
            columns: vec![
                Column::Name("ia".into()),
                Column::Index(2),
                Column::Name("ic".into()),
            ],
            ..Default::default()
        },
    )
    .expect_err("same column");
    assert!(
        err.to_string().contains("`ia` (also given as `2`)"),
        "{err}"
    );
    let err = parse_columns("ia,ib").expect_err("two");
    assert!(err.to_string().contains("give 3 (ia,ib,ic) or 6"), "{err}");
    let err = read(
        &text,
        &CsvConfig {
            columns: cols("2,3,9"),
            ..Default::default()
        },
    )
    .expect_err("out of range");
    assert_eq!(
        err.to_string(),
        "column 9 does not exist: the CSV has 7 column(s)"
    );
}

#[test]
fn no_row_is_dropped_silently() {
    let (text, rows) = table(10, ",", true);
    let lines: Vec<&str> = text.lines().collect();
    // A blank line between data rows.
    let mut blank = lines.clone();
    blank.insert(5, "");
    let err = read(&(blank.join("\n") + "\n"), &CsvConfig::default()).expect_err("blank");
    assert_eq!(
        err.to_string(),
        "line 6 is blank, between data rows; remove it if no sample is missing there"
    );
    // A blank line before the last row, and one of blanks between header and data.
    let mut last = lines.clone();
    last.insert(10, " \r");
    let err = read(&(last.join("\n") + "\n"), &CsvConfig::default()).expect_err("blank");
    assert!(err.to_string().starts_with("line 11 is blank"), "{err}");
    let mut first = lines.clone();
    first.insert(1, "");
    let err = read(&(first.join("\n") + "\n"), &CsvConfig::default()).expect_err("blank");
    assert!(err.to_string().starts_with("line 2 is blank"), "{err}");
    // A short row.
    let mut short = lines.clone();
    short[4] = "0.1,2.0";
    let err = read(&(short.join("\n") + "\n"), &CsvConfig::default()).expect_err("short");
    assert_eq!(
        err.to_string(),
        "line 5: the row has 2 field(s) where the first row has 7"
    );
    // NaN and empty cells.
    let nan = text.replacen(&rows[2][1].to_string(), "NaN", 1);
    let err = read(&nan, &CsvConfig::default()).expect_err("nan");
    assert!(
        err.to_string()
            .starts_with("line 4, column `ia`: NaN is not a finite"),
        "{err}"
    );
    // Trailing blank lines and a missing final newline keep every row.
    let d = read(&format!("{text}\n\n"), &CsvConfig::default()).expect("trailing");
    assert_eq!(d.ia.len(), 10);
    let d = read(text.trim_end(), &CsvConfig::default()).expect("no final newline");
    assert_eq!(d.ia.len(), 10);
}

#[test]
fn time_units_convert_to_integer_nanoseconds() {
    let text = "t,ia,ib,ic\n1.5,1,2,3\n1700000000000000001,1,2,3\n";
    let d = read(
        "t,ia,ib,ic\n1.5,1,2,3\n",
        &CsvConfig {
            time_column: Some(Column::Name("t".into())),
            time_unit: TimeUnit::Ms,
            ..Default::default()
        },
    )
    .expect("ms");
    assert_eq!(d.time_ns.expect("t")[0], 1_500_000);
    let d = read(
        &text.replace("1.5,", "5,"),
        &CsvConfig {
            time_column: Some(Column::Name("t".into())),
            time_unit: TimeUnit::Ns,
            ..Default::default()
        },
    )
    .expect("ns");
    assert_eq!(
        d.time_ns.expect("t"),
        [5, 1_700_000_000_000_000_001],
        "exact integers"
    );
}

#[test]
fn a_crlf_file_has_the_line_numbers_and_samples_of_its_lf_copy() {
    // The parser's CRLF default ended a row at its `\r` and counted the `\n` with the next:
    // every line number of a CRLF file came one too low.
    let (text, rows) = table(10, ",", true);
    let crlf = |t: &str| t.replace('\n', "\r\n");
    // Whole files read the same, a trailing blank CRLF line included; a quoted cell too.
    let d = read(&crlf(&text), &CsvConfig::default()).expect("CRLF reads");
    assert_currents(&d, &rows, 1.0);
    let d = read(&(crlf(&text) + "\r\n"), &CsvConfig::default()).expect("a last blank line");
    assert_currents(&d, &rows, 1.0);
    let quoted = text
        .replacen("t,ia", "\"t\",ia", 1)
        .replacen("vc\n", "\"vc\"\n", 1);
    let d = read(&crlf(&quoted), &CsvConfig::default()).expect("quoted header cells");
    assert_currents(&d, &rows, 1.0);
    let lines: Vec<&str> = text.lines().collect();
    let mut bad_cell = lines.clone();
    bad_cell[4] = "0.1,2,x,3,4,5,6";
    let mut short = lines.clone();
    short[6] = "0.1,2.0";
    let mut blank = lines.clone();
    blank.insert(5, "");
    for (edited, line) in [(bad_cell, "line 5"), (short, "line 7"), (blank, "line 6")] {
        let lf = edited.join("\n") + "\n";
        let lf_err = read(&lf, &CsvConfig::default())
            .expect_err("an error")
            .to_string();
        let crlf_err = read(&crlf(&lf), &CsvConfig::default())
            .expect_err("an error")
            .to_string();
        assert!(lf_err.starts_with(line), "{lf_err}");
        assert_eq!(crlf_err, lf_err);
    }
    // A file of `\r` alone (classic Mac) still reads.
    let d = read(&text.replace('\n', "\r"), &CsvConfig::default()).expect("CR reads");
    assert_currents(&d, &rows, 1.0);
}
