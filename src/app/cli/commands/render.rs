//! `sleigh-roll render`.

use super::*;

/// Run the subcommand (the arguments are its flags).
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    global: &Global,
    size: crate::app::cli::Size,
    cursor: Option<crate::app::cli::Point>,
    axes: crate::app::cli::AxesFlags,
    display: crate::app::cli::Display,
) -> Result<()> {
    let (mut s, name) = super::super::scenario(global)?;
    // Axes typed on the command line: a bad pair is a usage error.
    axes.apply(&mut s);
    s.validate().map_err(usage)?;
    // Deterministic output: braille unless --marker is given (whatever the locale), no
    // colour unless asked for, and then 24-bit (`auto`: when stdout supports colour).
    let env = Env::from_process();
    let env = Env {
        detected: env.detected.map(|_| ColorDepth::TrueColor),
        ..env
    };
    let mut opts = tui_options(&display, &env, ColorChoice::Never);
    if display.marker.is_none() {
        opts.marker = Marker::Braille;
    }
    if display.color == Some(ColorArg::Always) && !display.no_color {
        opts.color = ColorDepth::TrueColor;
    }
    opts.mouse = false;
    if let Some(p) = cursor {
        scenario::check_point(p.0, p.1).map_err(usage)?;
    }
    // Bounded a priori: a frame whose estimated work is over the budget is refused at once.
    if let Some(why) = crate::app::budget::render_refusal(&s, cursor.map(|p| (p.0, p.1))) {
        anyhow::bail!(why);
    }
    let (frame, errors) = crate::app::render::render_report(
        &s,
        &name,
        size.0,
        size.1,
        cursor.map(|p| (p.0, p.1)),
        &opts,
    )?;
    let mut out = std::io::stdout().lock();
    out.write_all(frame.as_bytes())?;
    if !frame.ends_with('\n') {
        out.write_all(b"\n")?;
    }
    out.flush()?;
    // The frame is printed either way; an analysis error in it fails the command.
    if !errors.is_empty() {
        anyhow::bail!("the frame shows an analysis error: {}", errors.join("; "));
    }
    Ok(())
}
