//! `drillsweep report`: the page a grid's run writes carries its tables
//! (every row, every column, numbers to single precision), its manifest in
//! words, no reference outside its folder; a folder that is not a result is
//! refused with its name. The page in a real browser: tests/browser.

use serde_json::Value;

use crate::common::{f64s, ok, read, refused, tmp, u64s};

/// The JSON the page embeds.
fn embedded(page: &str) -> Value {
    let start = page
        .find("<script id=\"data\" type=\"application/json\">")
        .unwrap();
    let body = &page[start..];
    let body = &body[body.find('>').unwrap() + 1..body.find("</script>").unwrap()];
    serde_json::from_str(&body.replace("<\\/", "</")).unwrap()
}

fn column<'a>(t: &'a Value, name: &str) -> &'a Value {
    t["columns"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn a_grid_writes_a_page_holding_its_tables_and_nothing_from_outside() {
    let d = tmp("report-grid");
    ok(
        &[
            "grid",
            "--rpm",
            "60:200:4",
            "--wob-klbf",
            "2:10:3",
            "--kc-n-per-m",
            "6e6",
            "--depth-m",
            "1800",
            "--census",
            "2",
            "--out",
            "g",
            "--quiet",
        ],
        &d,
    );
    let page = std::fs::read_to_string(d.join("g/report.html")).unwrap();
    // Self-contained: no script, style or picture is fetched from anywhere.
    for needle in ["http://", "https://", "<script src", "<link", "@import"] {
        let hits: Vec<_> = page
            .match_indices(needle)
            .map(|(i, _)| &page[i..(i + 80).min(page.len())])
            .collect();
        // The SVG namespace is a name, not a request.
        assert!(
            hits.iter()
                .all(|h| h.starts_with("http://www.w3.org/2000/svg")),
            "{needle}: {hits:?}"
        );
    }
    let v = embedded(&page);
    let cases = read(&d.join("g/cases.parquet"));
    let t = &v["tables"]["cases"];
    assert_eq!(t["rows"].as_u64().unwrap() as usize, cases.height());
    assert_eq!(t["columns"].as_array().unwrap().len(), cases.width());
    let ids: Vec<u64> = column(t, "case_id")["v"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    assert_eq!(ids, u64s(&cases, "case_id"));
    for name in ["omega_mr_rpm", "f_b_n", "ssi", "x_max_max_m", "mse_pa"] {
        let page: Vec<Option<f64>> = column(t, name)["v"]
            .as_array()
            .unwrap()
            .iter()
            .map(Value::as_f64)
            .collect();
        for (p, want) in page.iter().zip(f64s(&cases, name)) {
            if want.is_finite() {
                let p = p.unwrap();
                assert!(
                    (p - want).abs() <= 1e-7 * want.abs(),
                    "{name}: {p} against {want}"
                );
            }
        }
    }
    assert!(v["tables"]["attractors"]["rows"].as_u64().unwrap() > 0);
    let kinds: Vec<&str> = v["meta"]["charts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["color"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["regime", "census_class"]);
    let words = v["meta"]["words"].to_string();
    assert!(words.contains("12 of 12 cases done (0 failed)"), "{words}");
    assert!(
        words.contains("omega_mr_rpm from 60 to 200 (4 linear values)"),
        "{words}"
    );
}

#[test]
fn a_folder_that_is_no_result_is_refused_with_its_name() {
    let d = tmp("report-refused");
    refused(&d, &["report", "nowhere"], &["nowhere: no such folder"]);
    std::fs::create_dir_all(d.join("empty")).unwrap();
    refused(
        &d,
        &["report", "empty"],
        &["empty is not a drillsweep result folder", "manifest.json"],
    );
    std::fs::write(d.join("empty/manifest.json"), "{ not json").unwrap();
    refused(&d, &["report", "empty"], &["manifest.json: not valid JSON"]);
    std::fs::write(d.join("empty/manifest.json"), "{}").unwrap();
    refused(
        &d,
        &["report", "empty"],
        &["no table to report", "cases.parquet"],
    );
    std::fs::write(d.join("empty/cases.parquet"), "PAR1 cut short").unwrap();
    refused(
        &d,
        &["report", "empty"],
        &["cases.parquet: not a readable Parquet file"],
    );
}
