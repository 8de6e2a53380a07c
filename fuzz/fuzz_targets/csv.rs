//! The CSV reader: columns by name (the names: the first line's first three fields, so
//! that the fuzzer reaches the numbers), errors naming file, line and column. Invariant:
//! a table that reads has one value per line in every column.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let names: Vec<String> = text
        .lines()
        .next()
        .unwrap_or("")
        .split(',')
        .take(3)
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    if let Ok((lines, columns)) = figaroh_runtime::fuzzing::csv_table(text, &names) {
        assert_eq!(columns.len(), names.len());
        assert!(columns.iter().all(|c| c.len() == lines));
    }
});
