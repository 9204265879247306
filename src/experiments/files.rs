//! The files a run writes into its output folder, named `{object}_{what}…`:
//! the exported scene, the loss curve, a state as joint values, pictures and an
//! animated GIF. Every file is written atomically ([`crate::files::write_atomic`]), and a
//! label's files from an earlier run in the same folder are removed first.

use std::path::Path;

use super::{ExperimentError, loss_curve};
use crate::record::GraspRecord;
use crate::scene::{Renderer, Scene, SimulationState};

/// The extensions of the files an [`OutputDir`] writes.
const OUTPUT_EXTENSIONS: &[&str] = &["xml", "png", "json", "gif"];

/// Picture size \[px\].
const PICTURE: (u32, u32) = (640, 480);
/// GIF frame size \[px\].
const GIF_FRAME: (u16, u16) = (320, 240);

/// An output folder for one scene's files, and the files written into it
/// (relative to it).
pub(super) struct OutputDir<'a> {
    dir: &'a Path,
    scene: &'a Scene,
    name: &'a str,
    renderer: Option<Renderer>,
    files: Vec<String>,
}

impl<'a> OutputDir<'a> {
    /// Creates `dir` if needed; `name` (the object's label) prefixes every file. The files
    /// `{name}_*.{xml,png,json,gif}` an earlier run wrote there are removed, so the folder
    /// never mixes two runs of one label.
    pub(super) fn create(
        dir: &'a Path,
        scene: &'a Scene,
        name: &'a str,
    ) -> Result<Self, ExperimentError> {
        crate::files::create_folder(dir).map_err(|e| ExperimentError::io(dir, e))?;
        crate::files::remove_previous(dir, name, OUTPUT_EXTENSIONS)?;
        Ok(Self {
            dir,
            scene,
            name,
            renderer: None,
            files: Vec::new(),
        })
    }

    /// `{name}.grasp.json`: the grasp record.
    pub(super) fn record(&mut self, record: &GraspRecord) -> Result<(), ExperimentError> {
        let file = format!("{}.grasp.json", self.name);
        record.write(&self.dir.join(&file))?;
        self.files.push(file);
        Ok(())
    }

    /// `{name}_scene.xml`: the scene as self-contained MJCF.
    pub(super) fn scene(&mut self) -> Result<(), ExperimentError> {
        let file = format!("{}_scene.xml", self.name);
        self.scene.export(&self.dir.join(&file))?;
        self.files.push(file);
        Ok(())
    }

    /// `{name}_loss.png`: the synthesis loss per iteration.
    pub(super) fn loss_curve(&mut self, history: &[f64]) -> Result<(), ExperimentError> {
        let file = format!("{}_loss.png", self.name);
        loss_curve(
            &self.dir.join(&file),
            &format!("grasp synthesis loss, {}", self.name),
            &[("loss", history)],
        )?;
        self.files.push(file);
        Ok(())
    }

    /// `{name}_final_state.json`: the whole state as a [`crate::scene::StateFile`] (joint
    /// positions and velocities, actuator targets, by name and as arrays).
    pub(super) fn final_state(&mut self, state: &SimulationState) -> Result<(), ExperimentError> {
        let file = format!("{}_final_state.json", self.name);
        let values = state.to_file(self.scene.model());
        let text = serde_json::to_string_pretty(&values)
            .map_err(|e| ExperimentError::Plot(e.to_string()))?;
        crate::files::write_atomic(&self.dir.join(&file), |w| w.write_all(text.as_bytes()))?;
        self.files.push(file);
        Ok(())
    }

    /// `{name}_{what}_{camera}.png` for each camera: the scene at `qpos`, 640 × 480.
    pub(super) fn pictures(
        &mut self,
        qpos: &[f64],
        what: &str,
        cameras: &[&str],
    ) -> Result<(), ExperimentError> {
        let (scene, (w, h)) = (self.scene, PICTURE);
        let renderer = match &mut self.renderer {
            Some(renderer) => renderer,
            None => self.renderer.insert(Renderer::new(scene, w, h)?),
        };
        let mut data = scene.start_data();
        scene.reset(&mut data, qpos);
        for camera in cameras {
            let file = format!("{}_{what}_{camera}.png", self.name);
            renderer
                .render(&mut data, camera)?
                .save_png(&self.dir.join(&file))?;
            self.files.push(file);
        }
        Ok(())
    }

    /// `{name}_{what}.gif`: every second of the recorded states `frames` (each a
    /// `qpos`, recorded every 0.04 s, so shown 0.08 s apart at that speed) seen
    /// from `camera`, 320 × 240, looping.
    pub(super) fn gif(
        &mut self,
        frames: &[Vec<f64>],
        what: &str,
        camera: &str,
    ) -> Result<(), ExperimentError> {
        let file = format!("{}_{what}.gif", self.name);
        let path = self.dir.join(&file);
        let (scene, (w, h)) = (self.scene, GIF_FRAME);
        let mut renderer = Renderer::new(scene, u32::from(w), u32::from(h))?;
        let mut data = scene.start_data();
        crate::files::write_atomic(&path, |out| {
            let mut encoder = gif::Encoder::new(out, w, h, &[]).map_err(std::io::Error::other)?;
            encoder
                .set_repeat(gif::Repeat::Infinite)
                .map_err(std::io::Error::other)?;
            for qpos in frames.iter().step_by(2) {
                scene.reset(&mut data, qpos);
                let image = renderer
                    .render(&mut data, camera)
                    .map_err(std::io::Error::other)?;
                let mut frame = gif::Frame::from_rgb_speed(w, h, &image.rgb, 10);
                frame.delay = 8;
                encoder.write_frame(&frame).map_err(std::io::Error::other)?;
            }
            Ok(())
        })?;
        self.files.push(file);
        Ok(())
    }

    /// The files written, relative to the folder, in the order written.
    pub(super) fn files(self) -> Vec<String> {
        self.files
    }
}
