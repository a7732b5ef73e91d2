//! The command line: `illum [view|capture|devices] ...`.

use crate::common::settings::{Antialiasing, ContourDetector, Model, RenderSettings};
use crate::scene::mesh::Up;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "illum",
    version,
    about = "Illumination models on Vulkan, compared against an exact CPU reference",
    max_term_width = 100
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The command line of this process; `illum view --help` ends with the viewer's key map (the
/// one in `input::KEYMAP`). Exits with clap's message on a bad command line.
pub fn parse() -> Cli {
    use clap::{CommandFactory, FromArgMatches};
    let command = Cli::command().mut_subcommand("view", |c| c.after_help(super::input::keymap_text()));
    let matches = command.get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render headless (no window, no display) and write a PNG.
    Capture(CaptureArgs),
    /// Open the interactive viewer.
    View(ViewArgs),
    /// List the Vulkan devices and which one would be chosen.
    Devices(DeviceArgs),
    /// Speed against accuracy: time and compare every method variant, write CSV and charts.
    Bench(BenchArgs),
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Output folder for the CSV files and charts.
    #[arg(long, default_value = "bench-results")]
    pub out: PathBuf,
    /// Frame size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: Size,
    /// Measured frames per variant after warm-up (at least 50).
    #[arg(long, default_value_t = 60)]
    pub frames: u32,
    /// A small, fast sweep (320x180, few frames and variants) for tests.
    #[arg(long)]
    pub quick: bool,
    /// Run only these sections (comma-separated); without core, bench.txt is left as it is.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub only: Vec<crate::bench::sections::Section>,
    /// The peers' frame times from the same run (`name median_ms mean_ms` lines, as a peer
    /// timing script prints them), for the peer-scene rows' ratios.
    #[arg(long)]
    pub peer_times: Option<PathBuf>,
    #[command(flatten)]
    pub gpu: DeviceArgs,
}

impl BenchArgs {
    /// The bench's own configuration (the bench does not depend on the command line).
    pub fn config(&self) -> crate::bench::BenchConfig {
        crate::bench::BenchConfig {
            out: self.out.clone(),
            width: self.size.width,
            height: self.size.height,
            frames: self.frames,
            quick: self.quick,
            only: self.only.clone(),
            peer_times: self.peer_times.clone(),
            validation: self.gpu.validation,
            device: self.gpu.device.clone(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

impl OnOff {
    pub fn on(self) -> bool {
        self == OnOff::On
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    BlinnPhong,
    Gooch,
    /// glTF's physically based metallic-roughness model.
    Pbr,
}

impl From<ModelArg> for Model {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::BlinnPhong => Model::BlinnPhong,
            ModelArg::Gooch => Model::Gooch,
            ModelArg::Pbr => Model::Pbr,
        }
    }
}

/// A size given as WIDTHxHEIGHT, each 1..=16384.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    pub width: u32,
    pub height: u32,
}

pub fn parse_size(s: &str) -> Result<Size, String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("{s:?} is not WIDTHxHEIGHT (e.g. 1280x720)"))?;
    let parse = |v: &str, what: &str| -> Result<u32, String> {
        let n: u32 = v.trim().parse().map_err(|_| format!("{what} {v:?} is not a whole number"))?;
        if (1..=16384).contains(&n) {
            Ok(n)
        } else {
            Err(format!("{what} {n} is outside 1..=16384"))
        }
    };
    Ok(Size { width: parse(w, "width")?, height: parse(h, "height")? })
}

#[derive(Args, Debug, Clone)]
pub struct DeviceArgs {
    /// Use the first Vulkan device whose name contains this text (case-insensitive).
    #[arg(long)]
    pub device: Option<String>,
    /// Enable the Khronos validation layer; the run fails on any validation message.
    #[arg(long)]
    pub validation: bool,
}

#[derive(Args, Debug, Clone)]
pub struct ViewSettingsArgs {
    /// Illumination model.
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Procedural wood texture on the materials that use it.
    #[arg(long, value_enum)]
    pub texture: Option<OnOff>,
    /// Contour lines (default: on with Gooch, off with Blinn-Phong).
    #[arg(long, value_enum)]
    pub contours: Option<OnOff>,
    /// Side by side: one viewport per illumination model.
    #[arg(long)]
    pub compare: bool,
    /// Anti-aliasing (default analytic; docs/methods.md explains each).
    #[arg(long, value_enum)]
    pub aa: Option<Antialiasing>,
    /// Band-limited wood: only the turbulence octaves each pixel resolves (default on).
    #[arg(long, value_enum)]
    pub band_limit: Option<OnOff>,
    /// Energy-normalized Blinn-Phong specular, (s + 8) / (8π) (default off).
    #[arg(long)]
    pub energy_normalized: bool,
    /// How scene colours reach the display: off (clamped, the default) or neutral (Khronos
    /// PBR Neutral tone mapping, for scenes lit brighter than 1, as glTF lights often are).
    #[arg(long, value_enum)]
    pub tone_map: Option<crate::common::color::ToneMap>,
    /// The PBR model's specular anti-aliasing: subpixel (the lobe over the pixel's normals,
    /// the default), widened (the lobe widened by the normals' variance) or off.
    #[arg(long, value_enum)]
    pub specular_aa: Option<crate::common::settings::SpecularAa>,
    /// The PBR model's energy compensation for single scattering (default on).
    #[arg(long, value_enum)]
    pub energy_compensation: Option<OnOff>,
    /// Shadows: auto (the default: the lights whose `shadows` key is set, none under Gooch),
    /// on (every light, every model) or off.
    #[arg(long, value_enum)]
    pub shadows: Option<crate::common::shadows::ShadowMode>,
    /// Light from an environment: neutral (illum's studio), off, or a Radiance .hdr
    /// (equirectangular). Default: the neutral studio lights PBR alone; one named here lights
    /// PBR and is Blinn-Phong's ambient light.
    #[arg(long, value_name = "neutral|off|FILE.hdr", value_parser = crate::common::environment::Environment::parse)]
    pub environment: Option<crate::common::environment::Environment>,
    /// The shadow maps' filter: pcf (2×2 bilinear comparisons, the default) or hard (one).
    #[arg(long, value_enum)]
    pub shadow_filter: Option<crate::common::shadows::ShadowFilter>,
    /// Texels along each side of a shadow map (default 2048).
    #[arg(long, value_parser = clap::value_parser!(u32).range(64..=8192))]
    pub shadow_map_size: Option<u32>,
    /// The most cascades a directional light's shadow map is split into (1 to 4, default 4).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4))]
    pub shadow_cascades: Option<u32>,
    /// Particles of the scene's emitters: simulated and drawn (on, the default) or neither.
    #[arg(long, value_enum)]
    pub particles: Option<OnOff>,
    /// Contour line width in pixels.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub line_width: Option<u32>,
    /// How contour lines are found: geometry (default: object-space, anti-aliased),
    /// depth-normal (the G-buffer edge detector), absolute-depth (the weak baseline).
    #[arg(long, value_enum)]
    pub lines: Option<ContourDetector>,
    /// Contour line colour as RRGGBB hex (sRGB), e.g. 000000.
    #[arg(long, value_parser = parse_color)]
    pub line_color: Option<[f64; 3]>,
    /// A bare OBJ's up axis, turned to +y: x, -x, y (default), -y, z (most scans), -z.
    #[arg(long, value_parser = Up::parse, allow_hyphen_values = true)]
    pub up: Option<Up>,
    /// Crease angle for a model's normals the file lacks, degrees (default: from the mesh's
    /// shape: smooth for scans and sculpts, 35 for CAD parts and faceted models).
    #[arg(long, value_parser = parse_angle)]
    pub crease_angle: Option<f64>,
}

/// A simulation time in seconds, 0..=1e6.
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("{s:?} is not a number of seconds"))?;
    if (0.0..=1e6).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is outside 0..=1000000 seconds"))
    }
}

/// An angle in degrees, 0..=180.
pub fn parse_angle(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("{s:?} is not a number of degrees"))?;
    if (0.0..=180.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is outside 0..=180 degrees"))
    }
}

/// An sRGB hex colour "RRGGBB" to linear RGB.
pub fn parse_color(s: &str) -> Result<[f64; 3], String> {
    let hex = s.trim_start_matches('#');
    if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(format!("{s:?} is not a RRGGBB hex colour"));
    }
    let channel = |i: usize| -> Result<f64, String> {
        let v = u8::from_str_radix(&hex[i..i + 2], 16).map_err(|e| e.to_string())? as f64 / 255.0;
        // sRGB to linear (IEC 61966-2-1), since lines are composited in linear light.
        Ok(if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) })
    };
    Ok([channel(0)?, channel(2)?, channel(4)?])
}

impl ViewSettingsArgs {
    /// How a bare OBJ given on the command line is read.
    pub fn obj_options(&self) -> crate::scene::staging::ObjOptions {
        crate::scene::staging::ObjOptions { crease_deg: self.crease_angle, up: self.up.unwrap_or_default() }
    }

    /// The command line overrides the saved view: a model brings its default contours (on
    /// with Gooch), which `--contours` overrides in turn.
    pub fn apply_to_view(&self, view: &mut super::state::ViewState) {
        if let Some(m) = self.model {
            view.model = m.into();
            view.contours = view.model == Model::Gooch;
        }
        if let Some(t) = self.texture {
            view.wood = t.on();
        }
        if let Some(c) = self.contours {
            view.contours = c.on();
        }
        view.compare |= self.compare;
        if let Some(aa) = self.aa {
            view.aa = aa;
        }
        if let Some(up) = self.up {
            view.up = up;
        }
        if let Some(mode) = self.shadows {
            view.shadows = mode;
        }
    }

    /// `scene`'s own environment (its file's `"environment"`) into `s`, which the command line's
    /// `--environment` then overrides ([`apply`](Self::apply)); a file that cannot be read is an
    /// error naming it.
    pub fn apply_scene(scene: &crate::scene::graph::Scene, s: &mut RenderSettings) -> anyhow::Result<()> {
        use crate::common::environment::{Environment, EnvironmentLight};
        use crate::scene::graph::EnvironmentKey;
        s.environment = match &scene.environment {
            None => return Ok(()),
            Some(EnvironmentKey::Neutral) => Environment::On(EnvironmentLight::neutral()),
            Some(EnvironmentKey::Off) => Environment::Off,
            Some(EnvironmentKey::File(path)) => {
                Environment::On(EnvironmentLight::load(path).map_err(|e| anyhow::anyhow!("environment: {e}"))?)
            }
        };
        Ok(())
    }

    pub fn apply(&self, s: &mut RenderSettings) {
        if let Some(m) = self.model {
            s.model = m.into();
        }
        if let Some(t) = self.texture {
            s.wood = t.on();
        }
        if let Some(c) = self.contours {
            s.contours = Some(c.on());
        }
        if self.compare {
            s.compare = true;
        }
        if let Some(aa) = self.aa {
            s.aa = aa;
        }
        if let Some(b) = self.band_limit {
            s.band_limited_wood = b.on();
        }
        s.energy_normalized |= self.energy_normalized;
        if let Some(t) = self.tone_map {
            s.tone_map = t;
        }
        if let Some(aa) = self.specular_aa {
            s.pbr.specular_aa = aa;
        }
        if let Some(e) = self.energy_compensation {
            s.pbr.energy_compensation = e.on();
        }
        if let Some(e) = &self.environment {
            s.environment = e.clone();
        }
        let sh = &mut s.shadows;
        (sh.mode, sh.filter) = (self.shadows.unwrap_or(sh.mode), self.shadow_filter.unwrap_or(sh.filter));
        (sh.map_size, sh.cascades) =
            (self.shadow_map_size.unwrap_or(sh.map_size), self.shadow_cascades.unwrap_or(sh.cascades));
        if self.particles == Some(OnOff::Off) {
            s.particle_time = None;
        }
        if let Some(w) = self.line_width {
            s.contour.width = w;
        }
        if let Some(d) = self.lines {
            s.contour.detector = d;
        }
        if let Some(c) = self.line_color {
            s.contour.color = c;
        }
    }
}

#[derive(Args, Debug)]
pub struct CaptureArgs {
    /// Output PNG path.
    #[arg(long, default_value = "frame.png")]
    pub out: PathBuf,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: Size,
    /// A scene file (JSON), a glTF 2.0 file (.gltf, .glb) or a bare .obj; default: the built-in demo scene.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Frames to render (the last is written; the others warm up and time).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=10000))]
    pub frames: u32,
    /// Render in tiles of at most N x N pixels (default: only images over 1 GiB, in 2048-px tiles).
    #[arg(long, value_parser = clap::value_parser!(u32).range(64..=8192))]
    pub tile: Option<u32>,
    /// Show the particles this many seconds after the emitters start (default 2).
    #[arg(long, value_parser = parse_seconds)]
    pub time: Option<f64>,
    /// Draw the viewer's panel (F1) over the image, as the viewer shows it (untiled captures).
    #[arg(long)]
    pub overlay: bool,
    /// Also write the capture's timings to this JSON file (what the bench reads).
    #[arg(long)]
    pub report: Option<PathBuf>,
    #[command(flatten)]
    pub settings: ViewSettingsArgs,
    #[command(flatten)]
    pub gpu: DeviceArgs,
}

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A scene file (JSON), a glTF 2.0 file (.gltf, .glb) or a bare .obj; default: the built-in demo scene.
    pub scene: Option<PathBuf>,
    /// Presentation mode.
    #[arg(long, value_enum, default_value = "fifo")]
    pub present_mode: PresentMode,
    /// Where the camera and view settings persist (default: the XDG config folder).
    #[arg(long)]
    pub state: Option<PathBuf>,
    /// The folder screenshots (P) go to (default: the XDG pictures folder, ~/Pictures).
    #[arg(long)]
    pub screenshots: Option<PathBuf>,
    /// Initial window size, WIDTHxHEIGHT (default: the size saved with the view state, else
    /// 1280x720).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<Size>,
    /// Quit after this many frames (tests and timing); 0 runs until closed.
    #[arg(long, default_value_t = 0)]
    pub frames: u64,
    /// A JSON list of scripted steps (keys, resizes, minimize/restore, orbit) for automated runs.
    #[arg(long)]
    pub script: Option<PathBuf>,
    #[command(flatten)]
    pub settings: ViewSettingsArgs,
    #[command(flatten)]
    pub gpu: DeviceArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PresentMode {
    Fifo,
    Mailbox,
    Immediate,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every help text — the program's and each subcommand's, short and long — and the
    /// viewer's key map keep their lines within 100 columns (details in docs/usage.md).
    #[test]
    fn help_lines_fit_a_hundred_columns() {
        use clap::CommandFactory;
        let mut cli = Cli::command();
        cli.build();
        let mut texts = vec![super::super::input::keymap_text()];
        let mut commands = vec![cli.clone()];
        commands.extend(cli.get_subcommands().cloned());
        for mut c in commands {
            texts.push(c.render_help().to_string());
            texts.push(c.render_long_help().to_string());
        }
        for text in &texts {
            for line in text.lines() {
                assert!(line.chars().count() <= 100, "{} columns: {line}", line.chars().count());
            }
        }
        assert!(texts.iter().any(|t| t.contains("glTF 2.0")), "SCENE names glTF");
    }

    #[test]
    fn sizes() {
        assert_eq!(parse_size("1280x720"), Ok(Size { width: 1280, height: 720 }));
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("12").is_err());
        assert!(parse_size("axb").is_err());
        assert!(parse_size("99999x10").is_err());
        assert_eq!(parse_color("ff0000"), Ok([1.0, 0.0, 0.0]));
        assert!(parse_color("#12345").is_err() && parse_color("zzzzzz").is_err());
    }
}
