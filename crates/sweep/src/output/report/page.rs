//! The page itself: the style, the data as a JSON script block, the script.

use serde_json::Value;

const STYLE: &str = include_str!("report.css");
const SCRIPT: &str = include_str!("report.js");

/// Text safe inside an HTML element.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The page, with `data` (JSON) embedded where the script reads it. A `</`
/// inside the JSON is written `<\/` (the same string to a JSON reader), so
/// no value can close the script block.
pub(super) fn html(title: &Value, data: &str) -> String {
    let title = escape(title.as_str().unwrap_or("drillsweep report"));
    let data = data.replace("</", "<\\/");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src 'self' file: data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n\
         <title>{title}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n\
         <header><h1>{title}</h1><p class=\"sub\">drillsweep report: the page reads nothing from the network; the tables are in it, and linked beside it as Parquet.</p></header>\n\
         <main id=\"report\"><noscript>This page draws its pictures and tables with JavaScript.</noscript></main>\n\
         <div id=\"tip\" role=\"tooltip\" hidden></div>\n\
         <script id=\"data\" type=\"application/json\">{data}</script>\n\
         <script>\n{SCRIPT}</script>\n</body>\n</html>\n"
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn no_value_closes_the_script_block() {
        let page = super::html(&"a <b>".into(), r#"{"error":"</script><script>alert(1)"}"#);
        assert_eq!(page.matches("</script>").count(), 2, "{page}");
        assert!(page.contains("<title>a &lt;b&gt;</title>"));
    }
}
