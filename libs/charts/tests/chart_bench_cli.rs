//! `chart-bench`'s command line: `--help`, and an S-57 cell's folder standing for its `.000`.

use std::process::Command;

fn chart_bench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_chart-bench"))
        .args(args)
        .output()
        .expect("chart-bench runs")
}

#[test]
fn help_exits_0_and_a_bad_argument_2() {
    let o = chart_bench(&["--help"]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("--chart PATH"));
    assert_eq!(chart_bench(&["--frobnicate"]).status.code(), Some(2));
}

#[test]
fn a_cell_folder_is_its_base_cell_and_other_folders_are_refused() {
    let dir = std::env::temp_dir().join(format!("chart-bench-cli-{}", std::process::id()));
    let cell = dir.join("XX5CELL");
    std::fs::create_dir_all(&cell).unwrap();
    // Not a real cell: reading it fails, and the error names the .000 the folder stood for.
    std::fs::write(cell.join("XX5CELL.000"), b"not S-57").unwrap();
    std::fs::write(cell.join("XX5CELL.001"), b"not S-57").unwrap();
    let o = chart_bench(&[
        "--chart",
        cell.to_str().unwrap(),
        "--queries",
        "1",
        "--builds",
        "1",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("XX5CELL.000"), "{err}");
    // A folder with no chart in it is bad input, named.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = chart_bench(&["--chart", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no .000"));
    std::fs::remove_dir_all(&dir).ok();
}
