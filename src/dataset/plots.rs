//! A dataset's pictures: the valid rate per object, and a grid of sample
//! valid grasps.

use std::path::Path;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt32Type};
use arrow_array::{Array, RecordBatch};
use plotters::prelude::*;

use super::summary::Summary;
use super::{DatasetError, DatasetSpec, drawn_object};
use crate::scene::{Image, Renderer, Scene};

/// Size of one tile of the grasp grid \[px\].
const TILE: (u32, u32) = (240, 180);

fn plot_error(path: &Path, e: impl std::fmt::Display) -> DatasetError {
    DatasetError::Folder(format!("{}: {e}", path.display()))
}

/// `path`: a bar per object, its valid rate with the 95 % interval, written
/// atomically.
pub fn success_plot(summary: &Summary, path: &Path) -> Result<(), DatasetError> {
    crate::files::write_atomic_with_path(path, |tmp| {
        draw_success(summary, tmp).map_err(std::io::Error::other)
    })?;
    Ok(())
}

fn draw_success(summary: &Summary, path: &Path) -> Result<(), DatasetError> {
    let n = summary.objects.len().max(1);
    let root = BitMapBackend::new(path, (160 + 90 * n as u32, 400)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "valid grasps per object (95 % interval)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d((0..n).into_segmented(), 0.0..100.0)
        .map_err(|e| plot_error(path, e))?;
    let labels: Vec<String> = summary.objects.iter().map(|o| o.object.clone()).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .y_desc("valid [%]")
        .x_label_formatter(&|x| match x {
            SegmentValue::CenterOf(i) => labels.get(*i).cloned().unwrap_or_default(),
            _ => String::new(),
        })
        .draw()
        .map_err(|e| plot_error(path, e))?;
    chart
        .draw_series(summary.objects.iter().enumerate().map(|(i, o)| {
            let mut bar = Rectangle::new(
                [
                    (SegmentValue::Exact(i), 0.0),
                    (SegmentValue::Exact(i + 1), 100.0 * o.valid_rate.rate),
                ],
                GREEN.mix(0.6).filled(),
            );
            bar.set_margin(0, 0, 12, 12);
            bar
        }))
        .map_err(|e| plot_error(path, e))?;
    chart
        .draw_series(summary.objects.iter().enumerate().map(|(i, o)| {
            ErrorBar::new_vertical(
                SegmentValue::CenterOf(i),
                100.0 * o.valid_rate.low,
                100.0 * o.valid_rate.rate,
                100.0 * o.valid_rate.high,
                BLACK.filled(),
                10,
            )
        }))
        .map_err(|e| plot_error(path, e))?;
    root.present().map_err(|e| plot_error(path, e))
}

/// `path`: one row per object, its first `per_object` valid grasps seen from
/// the close-up camera (each object rebuilt as its grasp drew it, the arm and
/// hand at the grasp's joints), written atomically. Needs offscreen OpenGL.
pub fn grasp_grid(
    spec: &DatasetSpec,
    batch: &RecordBatch,
    per_object: usize,
    path: &Path,
) -> Result<(), DatasetError> {
    let objects = spec.check()?;
    let column = |name: &str| {
        batch
            .column_by_name(name)
            .ok_or_else(|| DatasetError::Folder(format!("the rows have no `{name}` column")))
    };
    let object_index = column("object_index")?.as_primitive::<UInt32Type>().clone();
    let grasp_index = column("grasp_index")?.as_primitive::<UInt32Type>().clone();
    let success = column("success")?.as_boolean().clone();
    let arm = column("arm")?.as_list::<i32>().clone();
    let hand = column("grasp")?.as_list::<i32>().clone();
    let floats = |a: &dyn Array| a.as_primitive::<Float64Type>().values().to_vec();
    let (w, h) = TILE;
    let columns = per_object.max(1);
    let mut grid = Image {
        width: w * columns as u32,
        height: h * objects.len() as u32,
        rgb: vec![255; (w * columns as u32 * h * objects.len() as u32 * 3) as usize],
    };
    let robot = spec.robot()?;
    for (o, base) in objects.iter().enumerate() {
        let rows = (0..batch.num_rows())
            .filter(|&r| object_index.value(r) as usize == o && success.value(r))
            .take(columns);
        for (c, r) in rows.enumerate() {
            let (object, _) = drawn_object(spec, base, grasp_index.value(r) as usize)?;
            let scene = Scene::of_robot(&object, &robot)?;
            let mut qpos = scene.start().qpos.clone();
            let hs = scene.handles();
            for (j, v) in hs.arm_joints.iter().zip(floats(arm.value(r).as_ref())) {
                qpos[j.qpos_adr] = v;
            }
            for (j, v) in hs.hand_joints.iter().zip(floats(hand.value(r).as_ref())) {
                qpos[j.qpos_adr] = v;
            }
            let mut data = scene.start_data();
            scene.reset(&mut data, &qpos);
            let tile = Renderer::new(&scene, w, h)?.render(&mut data, "closeup")?;
            paste(&mut grid, &tile, c as u32 * w, o as u32 * h);
        }
    }
    grid.save_png(path)?;
    Ok(())
}

/// Copies `tile` into `grid` with its top-left corner at (x, y).
fn paste(grid: &mut Image, tile: &Image, x: u32, y: u32) {
    for row in 0..tile.height {
        let from = (row * tile.width * 3) as usize;
        let to = (((y + row) * grid.width + x) * 3) as usize;
        let n = (tile.width * 3) as usize;
        grid.rgb[to..to + n].copy_from_slice(&tile.rgb[from..from + n]);
    }
}
