//! What lies on an engine road besides its random profile, and what the tyres feel of it: the
//! road crate's events (RoadProfile's `eventN_*`) and its tandem cam (RoadProfile's
//! `enveloping`), in the words `cargo xtask simulate` and the engine's protocol take them.

use road::profile::ORIGIN;
use road::{Event, EventKind, TandemCam, MAX_DISTANCE};

/// The events on the road and the cam of the tyres (`None`: each wheel follows the road under a
/// point); none of either by default, the paper's road.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Surface {
    pub events: Vec<Event>,
    pub cam: Option<TandemCam>,
}

/// An event from `KIND POSITION LENGTH HEIGHT [TRACKS]`: kind `bump`, `pothole`, `step` or
/// `block`, metres, tracks `both` (the default), `left` or `right`; within RoadProfile's ranges.
pub fn event(words: &[&str]) -> Result<Event, String> {
    let (kind, numbers, tracks) = match words {
        [kind, p, l, h] => (kind, [p, l, h], "both"),
        [kind, p, l, h, tracks] => (kind, [p, l, h], *tracks),
        _ => return Err("an event is KIND POSITION LENGTH HEIGHT [TRACKS]".into()),
    };
    let kind = match *kind {
        "bump" => EventKind::Bump,
        "pothole" => EventKind::Pothole,
        "step" => EventKind::Step,
        "block" => EventKind::Block,
        other => return Err(format!("{other:?} is no event: bump, pothole, step or block")),
    };
    let (left, right) = match tracks {
        "both" => (true, true),
        "left" => (true, false),
        "right" => (false, true),
        other => return Err(format!("{other:?} are no tracks: both, left or right")),
    };
    let mut values = [0.0; 3];
    for ((value, text), (name, lo, hi)) in values.iter_mut().zip(numbers).zip([
        ("position", ORIGIN, MAX_DISTANCE),
        ("length", 0.01, 100.0),
        ("height", -1.0, 1.0),
    ]) {
        *value = text.parse().map_err(|e| format!("{name} {text:?}: {e}"))?;
        if !(lo..=hi).contains(value) {
            return Err(format!("{name} {value} m lies outside [{lo}, {hi}] m"));
        }
    }
    let [position, length, height] = values;
    Ok(Event { kind, position, length, height, left, right })
}

/// A cam from `none`, or `tandem-cam` (also `tandemCam`, RoadProfile's item) with the sizes
/// `A B C SPACING` (RoadProfile's `cam_a` … `cam_spacing`) or without them (their defaults).
pub fn enveloping(words: &[&str]) -> Result<Option<TandemCam>, String> {
    match words {
        ["none"] => Ok(None),
        ["tandem-cam" | "tandemCam", sizes @ ..] => {
            let [a, b, c, spacing] = match sizes {
                [] => road::cam::DEFAULT,
                [a, b, c, s] => {
                    let mut size = [0.0; 4];
                    for (value, text) in size.iter_mut().zip([a, b, c, s]) {
                        *value = text.parse().map_err(|e| format!("cam size {text:?}: {e}"))?;
                    }
                    size
                }
                _ => return Err("tandem-cam takes no sizes or all four: A B C SPACING".into()),
            };
            TandemCam::new(a, b, c, spacing).map(Some)
        }
        _ => Err("enveloping is none or tandem-cam [A B C SPACING]".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_and_cams_are_read_and_checked() {
        let block = event(&["block", "5", "0.3", "0.12", "left"]).unwrap();
        assert_eq!(
            block,
            Event { kind: EventKind::Block, position: 5.0, length: 0.3, height: 0.12, left: true, right: false }
        );
        assert!(event(&["bump", "100", "0.5", "0.05"]).unwrap().right);
        for (bad, says) in [
            (&["cleat", "5", "0.3", "0.12"][..], "no event"),
            (&["block", "5", "0.3"], "KIND POSITION"),
            (&["block", "5", "0", "0.12"], "length 0 m"),
            (&["block", "5", "0.3", "NaN"], "height NaN"),
            (&["block", "-1e9", "0.3", "0.1"], "position"),
            (&["block", "5", "0.3", "0.1", "middle"], "no tracks"),
        ] {
            let error = event(bad).unwrap_err();
            assert!(error.contains(says), "{bad:?}: {error}");
        }
        assert_eq!(enveloping(&["none"]).unwrap(), None);
        let [a, b, c, s] = road::cam::DEFAULT;
        assert_eq!(enveloping(&["tandem-cam"]).unwrap(), Some(TandemCam::new(a, b, c, s).unwrap()));
        assert_eq!(
            enveloping(&["tandemCam", "0.5", "0.5", "2", "0.2"]).unwrap(),
            Some(TandemCam::new(0.5, 0.5, 2.0, 0.2).unwrap())
        );
        assert!(enveloping(&["tandem-cam", "0.1", "0.5", "2", "0.2"]).unwrap_err().contains("cam_spacing"));
        assert!(enveloping(&["tandem-cam", "0.6"]).unwrap_err().contains("all four"));
        assert!(enveloping(&["point"]).is_err());
    }
}
