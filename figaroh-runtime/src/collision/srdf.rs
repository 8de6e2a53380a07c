//! The `<disable_collisions link1 link2>` pairs of an SRDF (MoveIt's semantic robot
//! description); nothing else of the file is read.

use crate::Error;
use figaroh_codegen::model::xml_document;

/// A pair of link names whose collisions are not tested, with the line it is on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct DisabledPair {
    /// `link1`.
    pub link1: String,
    /// `link2`.
    pub link2: String,
    /// The line of its `<disable_collisions>` element.
    pub line: u32,
}

/// The `<disable_collisions>` children of the SRDF's `<robot>`; `file` names it in
/// errors (not XML, a root other than `<robot>`, a `link1` or `link2` missing, each
/// with its line).
pub(crate) fn disabled_pairs(text: &str, file: &str) -> Result<Vec<DisabledPair>, Error> {
    let doc = xml_document(text, file, "robot", " (an SRDF)")?;
    let line = |n: roxmltree::Node<'_, '_>| doc.text_pos_at(n.range().start).row;
    let root = doc.root_element();
    root.children()
        .filter(|n| n.has_tag_name("disable_collisions"))
        .map(|n| {
            let attr = |a: &str| {
                n.attribute(a).map(str::to_string).ok_or_else(|| {
                    Error::at_line(
                        file,
                        line(n),
                        format!("<disable_collisions> has no attribute {a} (required)"),
                    )
                })
            };
            Ok(DisabledPair {
                link1: attr("link1")?,
                link2: attr("link2")?,
                line: line(n),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_and_errors() {
        let srdf = r#"<?xml version="1.0"?>
<robot name="r">
  <group name="arm"><chain base_link="a" tip_link="c"/></group>
  <disable_collisions link1="a" link2="c" reason="Never"/>
  <disable_collisions link1="b" link2="d" reason="Adjacent"/>
</robot>"#;
        let p = disabled_pairs(srdf, "r.srdf").unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(
            (p[0].link1.as_str(), p[0].link2.as_str(), p[0].line),
            ("a", "c", 4)
        );
        assert_eq!(
            (p[1].link1.as_str(), p[1].link2.as_str(), p[1].line),
            ("b", "d", 5)
        );
        let e = disabled_pairs(
            "<robot>\n<disable_collisions link1=\"a\"/></robot>",
            "x.srdf",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.srdf:2: <disable_collisions> has no attribute link2 (required)"
        );
        let e = disabled_pairs(
            "<robot>\n<disable_collisions link1=\"a\" link2=\"b\">\n</robot>",
            "y.srdf",
        )
        .unwrap_err();
        assert_eq!((e.file(), e.line()), (Some("y.srdf"), Some(3)));
        let e = disabled_pairs("<srdf/>", "z.srdf").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("z.srdf:1: the root element is <srdf>"),
            "{e}"
        );
    }
}
