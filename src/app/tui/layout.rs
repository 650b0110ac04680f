//! Pane geometry: a pure function of the terminal size, shared by the view and by `update`
//! (mouse clicks map to chart coordinates through it).

use ratatui::layout::Rect;

/// Smallest usable terminal (columns).
pub const MIN_WIDTH: u16 = 60;
/// Smallest usable terminal (rows).
pub const MIN_HEIGHT: u16 = 20;
/// Width of the y tick-label gutter of a plot.
pub const Y_GUTTER: u16 = 7;

/// Below this width the Parameters pane is not a column of its own: the chart takes the full
/// width, and the parameters replace the trajectory pane while they have the focus (Tab).
pub const NARROW_WIDTH: u16 = 100;

/// Where each pane goes. A hidden pane has an empty rectangle (width 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Panes {
    /// Parameters (left column; bottom-left at narrow widths, only while focused).
    pub params: Rect,
    /// Stability chart pane (with border).
    pub chart: Rect,
    /// Roll trajectory pane (with border).
    pub trajectory: Rect,
    /// Floquet readout pane (with border).
    pub readout: Rect,
    /// Status bar (one line).
    pub status: Rect,
}

/// The layout for a terminal of `width` x `height` (None below the minimum); `params_focused`
/// shows the Parameters pane in place of the trajectory at narrow widths.
pub fn panes(width: u16, height: u16, params_focused: bool) -> Option<Panes> {
    if width < MIN_WIDTH || height < MIN_HEIGHT {
        return None;
    }
    let status = Rect::new(0, height - 1, width, 1);
    let body_h = height - 1;
    let narrow = width < NARROW_WIDTH;
    let params_w = if narrow {
        0
    } else if width >= 110 {
        34
    } else {
        27
    };
    let right_x = params_w;
    let right_w = width - params_w;
    let chart_h = (body_h * 11 / 20).max(8);
    let chart = Rect::new(right_x, 0, right_w, chart_h);
    let bottom_h = body_h - chart_h;
    // The readout gets priority over the trajectory: its compact form needs ~44 columns.
    let readout_w = if narrow {
        (right_w * 23 / 40).max(46)
    } else if right_w >= 80 {
        42
    } else {
        right_w / 2
    };
    let readout_w = readout_w.min(right_w);
    let traj_w = right_w - readout_w;
    let mut trajectory = Rect::new(right_x, chart_h, traj_w, bottom_h);
    let readout = Rect::new(right_x + traj_w, chart_h, readout_w, bottom_h);
    let params = if !narrow {
        Rect::new(0, 0, params_w, body_h)
    } else if params_focused {
        let p = trajectory;
        trajectory = Rect::new(right_x, chart_h, 0, 0);
        p
    } else {
        Rect::new(0, 0, 0, 0)
    };
    Some(Panes {
        params,
        chart,
        trajectory,
        readout,
        status,
    })
}

/// Inside of a bordered block.
pub fn inner(r: Rect) -> Rect {
    if r.width < 2 || r.height < 2 {
        return Rect::new(r.x, r.y, 0, 0);
    }
    Rect::new(r.x + 1, r.y + 1, r.width - 2, r.height - 2)
}

/// The plotting area of a plot drawn in `area` (minus the y gutter, the y-axis title row at
/// the top and the x tick row with the x-axis title at the bottom).
pub fn plot_area(area: Rect) -> Rect {
    if area.width <= Y_GUTTER + 2 || area.height < 4 {
        return Rect::new(area.x, area.y, 0, 0);
    }
    Rect::new(
        area.x + Y_GUTTER,
        area.y + 1,
        area.width - Y_GUTTER,
        area.height - 2,
    )
}

/// The chart's plotting rectangle for a terminal size (the canvas inside axes and border;
/// one row at the bottom of the pane is the legend).
pub fn chart_plot(width: u16, height: u16, params_focused: bool) -> Option<Rect> {
    let p = panes(width, height, params_focused)?;
    let i = inner(p.chart);
    let i = Rect::new(i.x, i.y, i.width, i.height.saturating_sub(1));
    let r = plot_area(i);
    (r.width > 0 && r.height > 0).then_some(r)
}
