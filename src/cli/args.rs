//! Argument groups shared by several subcommands, and typed argument values.

use std::path::PathBuf;
use std::str::FromStr;
use washout::error::InputError;
use washout::pipeline::Rates;

/// `--rate` and `--log-rate`.
#[derive(clap::Args, Debug, Clone)]
pub struct RateArgs {
    /// Simulation rate (Hz).
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    /// CSV rate (Hz); must divide the simulation rate.
    #[arg(long = "log-rate", default_value_t = 100.0)]
    pub log_rate: f64,
}

impl RateArgs {
    /// Validated rates.
    pub fn rates(&self) -> Result<Rates, InputError> {
        Rates::new(self.rate, self.log_rate)
    }
}

/// `--platform`.
#[derive(clap::Args, Debug, Clone)]
pub struct PlatformArgs {
    /// Built-in platform (default) or a platform file.
    #[arg(long, default_value = "default")]
    pub platform: String,
}

/// `--aircraft`.
#[derive(clap::Args, Debug, Clone)]
pub struct AircraftArgs {
    /// Built-in aircraft (c172, navion) or an aircraft file.
    #[arg(long, default_value = "c172")]
    pub aircraft: String,
}

/// `--cueing` for the commands that run several algorithms side by side.
#[derive(clap::Args, Debug, Clone)]
pub struct CueingArgs {
    /// Comma-separated algorithm names, parameter files and inline variants
    /// (`classical:x.hp_wn=4.0`), or `all`.
    #[arg(long, default_value = "classical")]
    pub cueing: String,
}

/// A frame size `WIDTHxHEIGHT`, each 16…8192 pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSize {
    pub width: u32,
    pub height: u32,
}

impl FromStr for FrameSize {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not WIDTHxHEIGHT with each 16…8192");
        let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
        let width: u32 = w.trim().parse().map_err(|_| bad())?;
        let height: u32 = h.trim().parse().map_err(|_| bad())?;
        if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
            return Err(bad());
        }
        Ok(FrameSize { width, height })
    }
}

/// A camera `AZIMUTH_DEG,ELEVATION_DEG,DISTANCE_M`: elevation −89…89°, distance 0.3…30 m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraArg {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub distance_m: f64,
}

impl FromStr for CameraArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{s}` is not AZIMUTH_DEG,ELEVATION_DEG,DISTANCE_M (elevation −89…89, distance 0.3…30)"
            )
        };
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        let [azimuth_deg, elevation_deg, distance_m] = v[..] else {
            return Err(bad());
        };
        if v.iter().any(|x| !x.is_finite())
            || !(0.3..=30.0).contains(&distance_m)
            || !(-89.0..=89.0).contains(&elevation_deg)
        {
            return Err(bad());
        }
        Ok(CameraArg {
            azimuth_deg,
            elevation_deg,
            distance_m,
        })
    }
}

/// A frame rate in (0, 1000] fps.
fn parse_fps(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1000.0 => Ok(v),
        _ => Err(format!("`{s}` is not a frame rate in 0…1000 fps")),
    }
}

/// Multisampling: 1 or 4.
fn parse_msaa(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(v @ (1 | 4)) => Ok(v),
        _ => Err(format!("`{s}` is not 1 or 4")),
    }
}

/// Offscreen frames of the rig (`--render`).
#[derive(clap::Args, Debug, Clone)]
pub struct RenderArgs {
    /// Also write PNG frames of each rig and side-by-side strips to DIR/frames/.
    #[arg(long)]
    pub render: bool,
    /// Frames per second of simulation time.
    #[arg(long, default_value = "10", value_parser = parse_fps)]
    pub fps: f64,
    /// Frame size of one rig, WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "640x360")]
    pub size: FrameSize,
    /// Multisampling of the frames: 1 (fastest on software adapters) or 4 (anti-aliased).
    #[arg(long, default_value = "4", value_parser = parse_msaa)]
    pub msaa: u32,
    /// Camera: azimuth (deg from forward toward right), elevation (deg), distance (m).
    #[arg(long, default_value = "65,18,3.4")]
    pub camera: CameraArg,
}

/// `--out DIR`.
#[derive(clap::Args, Debug, Clone)]
pub struct OutArgs {
    /// Output folder (created; files of an earlier run there that this run does not write
    /// again are removed).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_values_parse_and_reject() {
        assert_eq!(
            "640x360".parse::<FrameSize>(),
            Ok(FrameSize {
                width: 640,
                height: 360
            })
        );
        assert!("640".parse::<FrameSize>().is_err());
        assert!("8x8".parse::<FrameSize>().is_err());
        assert_eq!(
            "10,20,3".parse::<CameraArg>().map(|c| c.distance_m),
            Ok(3.0)
        );
        assert!("10,20".parse::<CameraArg>().is_err());
        assert!("10,90,3".parse::<CameraArg>().is_err());
        assert!("nan,20,3".parse::<CameraArg>().is_err());
        assert!(parse_fps("0").is_err() && parse_fps("inf").is_err() && parse_fps("30").is_ok());
        assert!(parse_msaa("2").is_err() && parse_msaa("4").is_ok());
    }
}
