//! Time along the played motion: the playback position in seconds (real time) or in
//! `u`, its speed factor, and the plot of speed and acceleration with the playback
//! cursor on it (a click on the plot moves the playback body there).

use egui::{RichText, Slider, Ui};
use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};

use super::plot::colour32;
use crate::app::playback::SPEED_RANGE;
use crate::app::time::TimeAxis;
use crate::app::{Action, Actions, ViewerApp};
use crate::layers::Rgb;

/// The label of the playback slider in seconds.
pub const SECONDS_SLIDER: &str = "time (s)";
/// The label of the speed factor's slider.
pub const SPEED_SLIDER: &str = "playback speed";

/// The playback position and pace: seconds and a speed factor along a fit with time
/// parameters, else `u` and the seconds per pass.
pub fn position(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    match app.playback_time() {
        Some(axis) => real_time(app, &axis, ui, actions),
        None => {
            let mut u = app.playback().u;
            if ui.add(Slider::new(&mut u, 0.0..=1.0).text("u")).changed() {
                actions.push(Action::SetPlaybackU(u));
            }
            let mut seconds = app.settings().play_seconds;
            if ui
                .add(
                    Slider::new(&mut seconds, 0.5..=60.0)
                        .logarithmic(true)
                        .text("seconds per pass"),
                )
                .changed()
            {
                actions.push(Action::SetPlaySeconds(seconds));
            }
            if app.doc().timestamps().is_some()
                && app.playback().spacing == motion_core::arc::Spacing::Uniform
            {
                ui.label(
                    RichText::new("real time needs a fit with time parameters")
                        .small()
                        .weak(),
                );
            }
        }
    }
}

fn real_time(app: &ViewerApp, axis: &TimeAxis, ui: &mut Ui, actions: &mut Actions) {
    let u = app.playback().u;
    let mut seconds = axis.seconds_at(u);
    if ui
        .add(
            Slider::new(&mut seconds, 0.0..=axis.seconds())
                .text(SECONDS_SLIDER)
                .max_decimals(3),
        )
        .changed()
    {
        actions.push(Action::SetPlaybackU(axis.u_at(seconds)));
    }
    ui.label(
        RichText::new(format!(
            "t = {:.6} s in the file's time, {:.3} s of {:.3} s",
            axis.time_at(u).as_seconds(),
            axis.seconds_at(u),
            axis.seconds()
        ))
        .small(),
    );
    let mut speed = app.playback().speed;
    if ui
        .add(
            Slider::new(&mut speed, SPEED_RANGE)
                .logarithmic(true)
                .suffix("x")
                .text(SPEED_SLIDER),
        )
        .on_hover_text("seconds of motion per second: 1x is real time")
        .changed()
    {
        actions.push(Action::SetPlaySpeed(speed));
    }
}

fn lighter(c: Rgb) -> Rgb {
    c.map(|v| v + (1.0 - v) * 0.55)
}

/// The plot of speed (or acceleration) along the played motion, against seconds or
/// `u`, with the playback cursor.
pub fn plot(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let Some(result) = app.motion(app.settings().playback) else {
        return;
    };
    let d = &result.derivatives;
    if d.speed.is_empty() {
        ui.label(RichText::new("no speeds: the rotation vanishes along the motion").weak());
        return;
    }
    ui.horizontal(|ui| {
        ui.label(RichText::new("Along the played motion").strong());
        let mut acceleration = app.plot_acceleration();
        ui.selectable_value(&mut acceleration, false, "speed");
        ui.selectable_value(&mut acceleration, true, "acceleration");
        if acceleration != app.plot_acceleration() {
            actions.push(Action::SetPlotAcceleration(acceleration));
        }
    });
    let (linear, angular, names, unit) = if app.plot_acceleration() {
        (
            &d.acceleration,
            &d.angular_acceleration,
            ["|a|", "|α| (rad)"],
            if d.in_seconds { "per s²" } else { "per u²" },
        )
    } else {
        (
            &d.speed,
            &d.angular_speed,
            ["|v|", "|ω| (rad)"],
            if d.in_seconds { "per s" } else { "per u" },
        )
    };
    let colour = result.spec.kind.colour();
    let cursor = result
        .time
        .map_or(app.playback().u, |t| t.seconds_at(app.playback().u));
    let response = Plot::new("derivatives")
        .height(130.0)
        // as the residual plot's: small, in the order drawn
        .legend(
            Legend::default()
                .text_style(egui::TextStyle::Small)
                .follow_insertion_order(true),
        )
        .x_axis_label(if d.in_seconds { "seconds" } else { "u" })
        .y_axis_label(unit)
        .allow_scroll(false)
        .show(ui, |plot| {
            plot.line(
                Line::new(names[0], PlotPoints::from(linear.clone())).color(colour32(colour)),
            );
            plot.line(
                Line::new(names[1], PlotPoints::from(angular.clone()))
                    .color(colour32(lighter(colour))),
            );
            plot.vline(VLine::new("playback", cursor).color(egui::Color32::WHITE));
            plot.pointer_coordinate()
        });
    if response.response.clicked()
        && let Some(at) = response.inner
    {
        let u = match result.time {
            Some(t) => t.u_at(at.x),
            None => at.x.clamp(0.0, 1.0),
        };
        actions.push(Action::SetPlaybackU(u));
    }
}
