"""Surveys: vendor CSV or LAS exports to a drillcpp.Survey (read_survey), and a
Survey's stations to the core's survey CSV (write_survey)."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._ffi import InvalidInputError
from ..case import Survey
from .channels import SURVEY_CHANNELS, SURVEY_NEEDS, ChannelMap, load_map
from .read import open_log
from .writers import write_table


def read_survey(path: str, channel_map: ChannelMap | str | None = None) -> Any:
    """A vendor survey export (CSV or LAS; columns like "MD (ft)", "Inc", "Azi",
    units from the header, a units row or the map; angles in degrees unless a
    unit says otherwise) as a drillcpp.Survey(md_m=..., inclination_deg=...,
    azimuth_deg=...). channel_map: keys md, inclination, azimuth (a ChannelMap
    or a map file's path). Rows with a null are refused naming the line."""
    cmap = load_map(channel_map, SURVEY_CHANNELS) if isinstance(channel_map, str) else channel_map
    with open_log(path, cmap, SURVEY_NEEDS, warn=lambda m: None, channels=SURVEY_CHANNELS) as log:
        ids, parts = [], []
        for i, b in log.blocks():
            ids.append(i)
            parts.append(b)
        if not parts:
            raise InvalidInputError(f"survey {path} has a header but no stations")
        ids_all, data = np.concatenate(ids), np.concatenate(parts)
        cols = {n: data[:, k] for k, n in enumerate(log.names)}
        md, inc, azi = cols["md_m"], cols["inclination_deg"], cols["azimuth_deg"]
        for r in range(len(md)):
            row = (md[r], inc[r], azi[r])
            if not all(math.isfinite(v) for v in row):
                raise InvalidInputError(f"survey {log.where(ids_all[r]).removeprefix('log ')}: a station needs md, "
                                        f"inclination and azimuth (a value is empty or null)")
            if r and md[r] <= md[r - 1]:
                raise InvalidInputError(f"survey {log.where(ids_all[r]).removeprefix('log ')}: md {md[r]:.6g} m "
                                        f"does not increase (the station before is at {md[r - 1]:.6g} m)")
    return Survey(md_m=md.tolist(), inclination_deg=inc.tolist(), azimuth_deg=azi.tolist())


def write_survey(survey: Any, path: str) -> int:
    """Writes a Survey's stations as the core's survey CSV (md_m,inclination_deg,
    azimuth_deg; ``[survey] file = "..."`` reads it); returns the station count."""
    data = np.column_stack([np.asarray(survey.md_m, float), np.asarray(survey.inclination_deg, float),
                            np.asarray(survey.azimuth_deg, float)])
    write_table(path, ["md_m", "inclination_deg", "azimuth_deg"], data)
    return len(data)
