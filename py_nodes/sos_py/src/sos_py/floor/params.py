"""Floor segmenter parameters: declared once in ``FLOOR_SPEC`` (unit, default, range, doc); the
dataclass and ``config/floor.yaml`` are made from it."""
from __future__ import annotations

from dataclasses import fields
from pathlib import Path

from sos_py.common.config import package_config, read_yaml
from sos_py.common.params import Param, params_dataclass


# Names are group/name as in config/floor.yaml (made from this list); fields are group_name.
FLOOR_SPEC = [
    Param('superpixels/method', 'slic', 'slic | slico | seeds | lsc | grid (cv2.ximgproc)'),
    Param('superpixels/scale', 0.75, 'image scale for superpixels, tracks and residuals (1.0 = 640x480)', 0.5, 1.0),
    Param('superpixels/region_size', 12, 'superpixel side in the near band (at full resolution)', 6, 24, unit='px'),
    Param('superpixels/far_region_size', 7, 'superpixel side beyond far_range_m (0 = one size everywhere)', 0, 16, unit='px'),
    Param('superpixels/far_range_m', 3.5, 'floor distance where the far band (small superpixels) starts', 2.0, 6.0, unit='m'),
    Param('superpixels/iterations', 3, 'SLIC/SEEDS iterations (cost ~linear)', 1, 10),
    Param('superpixels/ruler', 12.0, 'SLIC compactness (lower follows colour edges closer)', 5.0, 40.0),
    Param('superpixels/horizon_margin_px', 12, 'above the horizon still processed (tilt/pitch slack)', 0, 60, unit='px'),
    Param('tracks/max_corners', 600, 'KLT features', 100, 2000),
    Param('tracks/quality', 0.005, 'goodFeaturesToTrack quality level', 0.001, 0.05),
    Param('tracks/min_distance_px', 7, 'between features', 3, 20, unit='px'),
    Param('tracks/window_px', 15, 'LK window side', 7, 31, unit='px'),
    Param('tracks/levels', 3, 'LK pyramid levels', 0, 5),
    Param('tracks/min_tracks', 15, 'fewer floor tracks -> diagnostic, no blobs', 8, 100),
    Param('tracks/min_cells', 5, 'of an 8x6 grid the tracks must cover (else texture-less floor)', 3, 30),
    Param('tracks/ransac_px', 1.5, 'RANSAC inlier threshold (tracks-only mode)', 0.5, 4.0, unit='px'),
    Param('tracks/gate_px', 4.0, 'tracks this close to the predicted floor are floor candidates', 1.0, 20.0, unit='px'),
    Param('tracks/prediction_ok_px', 0.3, 'odometry prediction good enough to keep without a fit (no mount)', 0.1, 2.0, unit='px'),
    Param('tracks/min_motion_px', 0.5, 'median track motion below this = no motion (no odometry)', 0.1, 3.0, unit='px'),
    Param('tracks/min_baseline_m', 0.02, 'odometry translation below this = no parallax', 0.005, 0.2, unit='m'),
    Param('tracks/fallback_floor_fraction', 0.6, 'lower image fraction taken as floor when the mount is unknown', 0.2, 0.8),
    Param('residual/mode', 'photometric', 'photometric = RMS normal flow of the pre-warped frame; grid = LK on a pixel grid'),
    Param('residual/grid_step_px', 4, 'between grid points', 2, 8, unit='px'),
    Param('residual/grid_window_px', 11, 'LK window', 7, 21, unit='px'),
    Param('residual/grid_min_eig', 0.3, 'min eigenvalue (cv2.cornerMinEigenVal, float image) to use a grid point', 0.05, 5.0),
    Param('residual/quantile', 0.75, "quantile of a superpixel's point errors taken as its error", 0.5, 0.95),
    Param('residual/blur_sigma_px', 1.0, 'blur before the photometric residual', 0.0, 3.0, unit='px'),
    Param('residual/grad_floor', 4.0, 'grey levels/px added to the gradient (flat areas)', 1.0, 10.0),
    Param('residual/min_texture', 4.0, 'mean squared gradient for full unary weight', 1.0, 50.0),
    Param('residual/track_weight', 0.0, "weight of one KLT track against the dense error (0: dense error only; a noisy camera's tracks slide along plank edges)", 0.0, 2.0),
    Param('residual/min_height_m', 0.01, 'apparent height needed before an error counts', 0.005, 0.05, unit='m'),
    Param('residual/nominal_height_m', 0.5, 'camera height assumed when it is unknown', 0.2, 2.0, unit='m'),
    Param('appearance/weight', 1.0, 'colour-novelty unary on/off (0 = homography error only)', 0.0, 2.0),
    Param('appearance/tau', 5.0, 'colour novelty (local floor spread units) equivalent to mrf/tau', 3.0, 12.0),
    Param('appearance/neighbours', 30, 'floor superpixels in the local floor model', 10, 80),
    Param('appearance/row_weight', 6.0, 'an image row counts this many columns when finding them', 1.0, 12.0),
    Param('appearance/anchor_px', 32.0, 'between the local models along a row (full resolution)', 8.0, 64.0, unit='px'),
    Param('appearance/broad_exclude', 4.0, "superpixels this far from their band of rows' floor colour (robust spread units) are not floor for the local model (a big object near the camera fills its own neighbourhood; 0 = off)", 0.0, 20.0),
    Param('appearance/floor_min_weight', 0.0, 'unary weight (texture) a floor candidate of the local model needs', 0.0, 1.0),
    Param('appearance/brightness_weight', 0.5, 'a brightness difference counts this much of a chromaticity one (seams, grout and shadows are darker floor)', 0.0, 1.0),
    Param('appearance/min_spread', 0.5, 'spread floor of log brightness / chromaticity (x300) units', 0.1, 3.0),
    Param('mrf/tau', 3.0, 'error (noise sigmas) where object and floor labels cost the same', 1.5, 6.0),
    Param('mrf/sigma_min_px', 0.03, 'smallest noise level', 0.01, 0.3, unit='px'),
    Param('mrf/band_superpixels', 120, 'superpixels per band of rows for the noise/colour models', 30, 500),
    Param('mrf/lambda', 0.6, 'Potts smoothness weight (eq. 3 lambda_2)', 0.0, 5.0),
    Param('mrf/contrast', 1.5, 'contrast scale of the Potts weight', 0.5, 5.0, unit='sigmas'),
    Param('blobs/min_area_px', 6, 'smallest blob (at full resolution)', 2, 100, unit='px'),
    Param('blobs/max_width_m', 0.6, 'wider blobs are furniture/walls', 0.2, 2.0, unit='m'),
    Param('blobs/max_count', 25, 'more blobs than this = noise, reported as a diagnostic', 5, 100),
    Param('blobs/max_nonfloor_fraction', 0.35, 'of the floor region; more = wrong homography, diagnostic', 0.1, 0.8),
    Param('blobs/min_peak_sigma', 3.3, 'strongest superpixel of a blob, in sigmas (mrf/tau units)', 2.0, 10.0),
    Param('blobs/max_range_m', 8.0, 'farther blobs are wall bottoms / beyond the search range', 4.0, 20.0, unit='m'),
    Param('blobs/refine_novelty', 5.0, 'pixel colour novelty (appearance units) kept when fitting a blob to its pixels, 0 = off', 0.0, 10.0),
    Param('blobs/split_tall', False, 'cut furniture/walls (above the horizon) away from blobs touching them'),
    Param('blobs/reject_flat_in_depth', True, 'drop blobs whose depth returns all lie on the floor (texture, shadow)'),
    Param('blobs/structure_height_m', 0.3, 'depth returns this high where a blob stands: the foot of furniture', 0.15, 1.0, unit='m'),
    Param('blobs/structure_radius_m', 0.1, '...within this of the blob (plus half its width; 0 = off)', 0.0, 0.5, unit='m'),
    Param('blobs/flat_check_range_m', 1.5, '...only this near (farther the depth noise hides 2 cm objects)', 0.5, 4.0, unit='m'),
    Param('blobs/max_height_m', 0.5, 'taller blobs are furniture legs or door frames', 0.15, 2.0, unit='m'),
    Param('blobs/min_floor_behind', 0.5, 'fraction of floor-coloured pixels just above a blob (0 = off)', 0.0, 1.0),
    Param('blobs/floor_behind_novelty', 5.0, '...floor-coloured: colour novelty (appearance units) below this', 1.0, 10.0),
    Param('blobs/max_behind_change', 4.0, 'colour change behind vs in front of a blob (appearance units, 0 = off)', 0.0, 20.0),
    Param('blobs/behind_check_range_m', 4.0, '...checked from this range on (walls are far; near, plank seams)', 0.0, 8.0, unit='m'),
    Param('blobs/close_px', 2, "vertical closing that joins a far object's top and bottom", 0, 5, unit='px'),
    Param('blobs/merge_gap_px', 80, 'hand-held (no mount): blobs one above the other this close with no floor measured between them are one object (0 = off)', 0, 200, unit='px'),
    Param('blobs/min_appearance', 3.0, 'colour novelty a blob needs unless its parallax alone is strong', 0.0, 10.0),
    Param('blobs/parallax_only_sigma', 10.0, 'sigmas of homography error that suffice without colour...', 4.0, 30.0),
    Param('blobs/parallax_only_range_m', 3.0, '...within this range (far parallax noise ~ object parallax)', 1.0, 6.0, unit='m'),
    Param('blobs/flat_parallax_range_m', 0.0, 'colour-found blobs this near need parallax (0 = off; 1.5 helps without depth)', 0.0, 3.0, unit='m'),
    Param('blobs/min_near_parallax', 1.5, 'sigmas of homography error such a near blob needs', 0.5, 5.0),
    Param('localization/pixel_sigma_px', 1.0, 'contact-row uncertainty', 0.3, 3.0, unit='px'),
    Param('localization/tilt_sigma_deg', 0.5, 'camera pitch uncertainty (robot rocking)', 0.0, 3.0, unit='deg'),
    Param('localization/depth_max_m', 4.0, 'depth returns used up to this range', 1.0, 4.5, unit='m'),
    Param('localization/depth_min_points', 5, 'valid returns on a blob to use its depth', 1, 100),
    Param('localization/depth_check_sigma', 3.0, 'pinhole and depth positions must agree within', 1.0, 10.0, unit='sigmas'),
    Param('depth_objects/enabled', True, 'look for small objects standing in the depth image, missed by the parallax test'),
    Param('depth_objects/range_m', 3.5, "only this near (beyond, the Kinect's noise hides small objects)", 1.0, 4.5, unit='m'),
    Param('depth_objects/min_points', 40, 'depth returns above the floor an object needs', 5, 1000),
    Param('depth_objects/max_extent_m', 0.3, 'larger groups of returns are not small objects', 0.1, 1.0, unit='m'),
    Param('depth_objects/max_height_m', 0.3, 'groups touching anything taller are walls or furniture', 0.1, 1.0, unit='m'),
    Param('depth_objects/same_m', 0.2, 'a depth object this close to a parallax blob is that blob', 0.0, 1.0, unit='m'),
    Param('tracker/gate_m', 0.35, 'association gate (minimum)', 0.1, 1.0, unit='m'),
    Param('tracker/gate_fraction', 0.08, 'of the distance, association gate growth with range', 0.0, 0.2),
    Param('tracker/min_hits', 2, 'frames before a track is published', 1, 10),
    Param('tracker/max_misses', 10, 'frames without a match before a track is dropped', 1, 100),
]
# comments of the groups in config/floor.yaml
FLOOR_GROUPS = {"appearance": "colour novelty: each superpixel against the floor superpixels around it",
                "depth_objects": "small objects standing in the depth image, missed by the parallax test"}


@params_dataclass(FLOOR_SPEC, error=ValueError, what="floor parameter")
class FloorParams:
    """The floor segmenter's parameters: one field per ``FLOOR_SPEC`` entry."""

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
        values = {}
        for k, v in flat.items():
            default = known[k].default
            try:
                if isinstance(default, bool) and isinstance(v, str):
                    v = {"true": True, "false": False}.get(v.lower(), v)
                    if isinstance(v, str):
                        raise ValueError(v)
                values[k] = type(default)(v)
            except (TypeError, ValueError) as e:
                raise ValueError(f"floor parameter {k}: expected {type(default).__name__}, "
                                 f"got {v!r}") from e
        return cls(**values)

    @classmethod
    def load(cls, path: str | Path | None = None) -> "FloorParams":
        data = read_yaml(Path(path) if path else package_config("floor.yaml"), "floor parameters")
        return cls.from_dict(data.get("floor", data))
