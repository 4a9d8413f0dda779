"""Floor segmenter parameters: one dataclass, filled from ``config/floor.yaml`` (the single source)."""
from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

from sos_py.common.config import package_config, read_yaml



@dataclass
class FloorParams:
    # superpixels
    superpixels_method: str = "slic"
    superpixels_scale: float = 0.75
    superpixels_region_size: int = 12
    superpixels_far_region_size: int = 7
    superpixels_far_range_m: float = 3.5
    superpixels_iterations: int = 3
    superpixels_ruler: float = 12.0
    superpixels_horizon_margin_px: int = 12
    # tracks
    tracks_max_corners: int = 600
    tracks_quality: float = 0.005
    tracks_min_distance_px: int = 7
    tracks_window_px: int = 15
    tracks_levels: int = 3
    tracks_min_tracks: int = 15
    tracks_min_cells: int = 5
    tracks_ransac_px: float = 1.5
    tracks_gate_px: float = 4.0
    tracks_prediction_ok_px: float = 0.3
    tracks_min_motion_px: float = 0.5
    tracks_min_baseline_m: float = 0.02
    tracks_fallback_floor_fraction: float = 0.6
    # residual and MRF
    residual_mode: str = "photometric"
    residual_grid_step_px: int = 4
    residual_grid_window_px: int = 11
    residual_grid_min_eig: float = 0.3
    residual_quantile: float = 0.75
    residual_blur_sigma_px: float = 1.0
    residual_grad_floor: float = 4.0
    residual_min_texture: float = 4.0
    residual_track_weight: float = 0.0
    residual_min_height_m: float = 0.01
    residual_nominal_height_m: float = 0.5
    mrf_tau: float = 3.0
    mrf_sigma_min_px: float = 0.03
    mrf_band_superpixels: int = 120
    mrf_lambda: float = 0.6
    mrf_contrast: float = 1.5
    appearance_weight: float = 1.0
    appearance_tau: float = 5.0
    appearance_min_spread: float = 0.5
    appearance_neighbours: int = 30
    appearance_row_weight: float = 6.0
    appearance_anchor_px: float = 32.0
    appearance_brightness_weight: float = 0.5
    appearance_floor_min_weight: float = 0.0
    appearance_broad_exclude: float = 4.0
    # blobs
    blobs_min_area_px: int = 6
    blobs_max_width_m: float = 0.6
    blobs_max_count: int = 25
    blobs_max_nonfloor_fraction: float = 0.35
    blobs_min_peak_sigma: float = 3.3
    blobs_max_range_m: float = 8.0
    blobs_min_appearance: float = 3.0
    blobs_refine_novelty: float = 5.0
    blobs_split_tall: bool = False
    blobs_close_px: int = 2
    blobs_merge_gap_px: int = 80
    blobs_max_height_m: float = 0.5
    blobs_min_floor_behind: float = 0.5
    blobs_floor_behind_novelty: float = 5.0
    blobs_max_behind_change: float = 4.0
    blobs_behind_check_range_m: float = 4.0
    blobs_reject_flat_in_depth: bool = True
    blobs_structure_height_m: float = 0.3
    blobs_structure_radius_m: float = 0.1
    blobs_flat_check_range_m: float = 1.5
    blobs_parallax_only_sigma: float = 10.0
    blobs_parallax_only_range_m: float = 3.0
    blobs_flat_parallax_range_m: float = 0.0
    blobs_min_near_parallax: float = 1.5
    # localisation
    localization_pixel_sigma_px: float = 1.0
    localization_tilt_sigma_deg: float = 0.5
    localization_depth_max_m: float = 4.0
    localization_depth_min_points: int = 5
    localization_depth_check_sigma: float = 3.0
    # objects found in depth (near, where the Kinect has it)
    depth_objects_enabled: bool = True
    depth_objects_range_m: float = 3.5
    depth_objects_min_points: int = 40
    depth_objects_max_extent_m: float = 0.3
    depth_objects_max_height_m: float = 0.3
    depth_objects_same_m: float = 0.2
    # tracker
    tracker_gate_m: float = 0.35
    tracker_gate_fraction: float = 0.08
    tracker_min_hits: int = 2
    tracker_max_misses: int = 10

    @classmethod
    def from_dict(cls, d: dict) -> "FloorParams":
        """From a nested mapping ``{group: {name: value}}`` or flat ``group/name`` keys."""
        flat = {}
        for k, v in (d or {}).items():
            if isinstance(v, dict):
                for k2, v2 in v.items():
                    flat[f"{k}_{k2}"] = v2
            else:
                flat[k.replace("/", "_")] = v
        known = {f.name: f for f in fields(cls)}
        unknown = sorted(set(flat) - set(known))
        if unknown:
            raise ValueError(f"unknown floor parameter(s): {', '.join(unknown)}")
        out = cls()
        for k, v in flat.items():
            default = getattr(out, k)
            try:
                if isinstance(default, bool) and isinstance(v, str):
                    v = {"true": True, "false": False}.get(v.lower(), v)
                    if isinstance(v, str):
                        raise ValueError(v)
                setattr(out, k, type(default)(v))
            except (TypeError, ValueError) as e:
                raise ValueError(f"floor parameter {k}: expected {type(default).__name__}, "
                                 f"got {v!r}") from e
        return out

    @classmethod
    def load(cls, path: str | Path | None = None) -> "FloorParams":
        data = read_yaml(Path(path) if path else package_config("floor.yaml"), "floor parameters")
        return cls.from_dict(data.get("floor", data))
