//! Text fitting: wrapping a text at spaces to a width measured with the embedded font, and
//! shrinking it (at most to 0.6 of its size, then an ellipsis) until it fits a number of lines.

use super::*;

/// Split `text` into lines no wider than `width` at `size`, at spaces; a word wider than the
/// line stays whole (the caller shrinks the size until it fits).
pub(super) fn wrap(text: &str, size: f64, width: f64) -> Vec<String> {
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        let cand = if cur.is_empty() {
            word.to_string()
        } else {
            format!("{cur} {word}")
        };
        if cur.is_empty() || font::text_width(&cand, size) <= width {
            cur = cand;
        } else {
            lines.push(std::mem::take(&mut cur));
            cur = word.to_string();
        }
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Wrap `text` into at most `max_lines` lines of `width`, shrinking from `size` (to 0.6 of it
/// at least; below that the last line is cut with an ellipsis): (lines, size).
pub(super) fn fit(text: &str, size: f64, width: f64, max_lines: usize) -> (Vec<String>, f64) {
    let mut s = size;
    loop {
        let lines = wrap(text, s, width);
        let fits =
            lines.len() <= max_lines && lines.iter().all(|l| font::text_width(l, s) <= width);
        if fits || s <= size * 0.6 {
            if fits {
                return (lines, s);
            }
            // Still too long at the smallest size: keep what fits, ending in an ellipsis.
            let mut out: Vec<String> = Vec::new();
            for l in lines.into_iter().take(max_lines) {
                let mut l = l;
                while font::text_width(&l, s) > width && !l.is_empty() {
                    l.pop();
                }
                out.push(l);
            }
            if let Some(last) = out.last_mut() {
                while !last.is_empty() && font::text_width(&format!("{last}…"), s) > width {
                    last.pop();
                }
                last.push('…');
            }
            return (out, s);
        }
        s *= 0.92;
    }
}
