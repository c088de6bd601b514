//! The page: one HTML file with the style, the vendored three.js bundle, the scene JSON and
//! our script inlined, so that it opens from `file://` with no network.

use crate::error::{Error, Result};
use crate::scene::Scene;

/// The page's skeleton (`web/page.html`): `{{title}}`, `{{style}}`, `{{three}}`,
/// `{{scene}}` and `{{app}}` are replaced.
const TEMPLATE: &str = include_str!("../web/page.html");
/// The page's style sheet.
const STYLE: &str = include_str!("../web/replay.css");
/// three.js and its OrbitControls as one script defining the global `THREE`
/// (`vendor/revendor` builds it from the npm packages pinned in `vendor/package.json`).
const THREE: &str = include_str!("../vendor/three.bundle.min.js");
/// Our script: decodes the scene and draws it, with the controls and the panel.
const APP: &str = include_str!("../web/replay.js");

/// Escapes text for an HTML element's content.
fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Makes script text safe inside `<script>`: `</` cannot appear (it could close the
/// element); `<\/` means the same in JSON strings and in JavaScript string literals.
fn escape_script(s: &str) -> String {
    s.replace("</", "<\\/")
}

/// The scene as the JSON the page embeds.
///
/// # Errors
/// [`Error::Json`] (a broken internal invariant: every field serialises).
pub fn scene_json(scene: &Scene) -> Result<String> {
    serde_json::to_string(scene).map_err(|source| Error::Json { source })
}

/// The page of a scene.
///
/// # Errors
/// As [`scene_json`].
pub fn html(scene: &Scene) -> Result<String> {
    let json = escape_script(&scene_json(scene)?);
    // Replaced in this order, each once: the inserted text is never searched again.
    let mut out = String::with_capacity(TEMPLATE.len() + THREE.len() + APP.len() + json.len());
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let end = start
            + rest[start..]
                .find("}}")
                .expect("template placeholders close")
            + 2;
        match &rest[start..end] {
            "{{title}}" => out.push_str(&escape_html(&scene.title)),
            "{{style}}" => out.push_str(STYLE),
            "{{three}}" => out.push_str(&escape_script(THREE)),
            "{{scene}}" => out.push_str(&json),
            "{{app}}" => out.push_str(&escape_script(APP)),
            other => panic!("web/page.html has an unknown placeholder {other}"),
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_text_cannot_close_its_element() {
        assert_eq!(
            escape_script(r#"{"a":"</script>"}"#),
            r#"{"a":"<\/script>"}"#
        );
        assert_eq!(escape_html("a<b & c>"), "a&lt;b &amp; c&gt;");
    }
}
