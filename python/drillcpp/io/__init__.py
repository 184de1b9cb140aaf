"""Rig data in and out: the one reader and writer of logs and surveys that the
CLI, ``drillcpp.estimate`` and the demo use.

Reading a log (``open_log``, ``read_log``): CSV (any delimiter of ``,`` ``;``
tab, a BOM, CRLF, quoted headers, an optional units row under the header,
comma decimals in ``;``/tab files), LAS 2.0 (lasio) and WITSML 1.4.1 ``log``
objects (defusedxml). Columns are found by a channel map (a ``[log]`` table of
the case file, or ``--map FILE.toml``) or by the usual mnemonics (``ALIASES``);
units go through pint (``unit_factor``): the file's units (units row, header
``"ROP (ft/h)"``, LAS/WITSML curve units, or the map's) are converted to SI.
Empty cells and the usual null values (-999.25, -9999, NaN, NULL) are dropouts
(NaN). Time: elapsed seconds (any time unit), Unix epoch seconds or ISO 8601
stamps (naive stamps are UTC); absolute times become seconds since the log's
first row (``Log.time_origin``). The rows come out in SI, named as the
observer's measurement columns (``t_s``, ``omega_td_rad_s``, ``tau_top_Nm`` or
``tau_motor_Nm``, ``rop_m_s``, ``bit_depth_m``, ``hole_depth_m``, ``wob_N``,
``on_bottom``; ``hook_load_N`` is read but not used by the observer).

Writing (``open_output``, ``write_table``): CSV or LAS 2.0 (by the extension),
in SI (the names carry the unit: today's format) or field units (rpm, kft.lbf,
klbf, ft/h, ft; the names carry those units). Output goes to PATH.part and is
renamed to PATH when complete.

Surveys (``read_survey``, ``write_survey``): vendor CSV or LAS exports
("MD (ft)", "Inc", "Azi"...) to a ``drillcpp.Survey`` or to the core's
``md_m,inclination_deg,azimuth_deg`` CSV.

CSV is read block by block (bounded memory); LAS and WITSML files are read
whole (refused over ``MAX_WHOLE_FILE_BYTES``; WITSML parsed as it streams, its
rows held as numbers). Every bad input raises
InvalidInputError naming the file, the line and the column.

The modules, each importing only those before it: drillcpp.units (rig units
through pint), channels (channels, maps, columns to channels), log (the Log:
clock, nulls, SI), csv, las, witsml (the readers), writers (CSV and LAS out),
read (open_log, read_log), survey (read_survey, write_survey); wits0 (WITS
level 0 frames: items, parser, writer) and wits0_source (a live WITS0 feed
as a Log: TCP, standard input, a serial device). This package
hands their names on: ``drillcpp.io.read_log`` and the rest."""
from ..units import QUANTITIES, normalise_unit, unit_factor
from .channels import (ALIASES, ESTIMATE_NEEDS, LOG_CHANNELS, NULL_NUMBERS, NULL_WORDS, RIG_CHANNELS, SURVEY_CHANNELS,
                       SURVEY_NEEDS, Channel, ChannelMap, case_log_map, load_map, parse_map)
from .csv import HEADER_SEARCH_LINES, CsvLog, Follow
from .las import LAS_VERSIONS, MAX_LAS_HEADER_ITEMS, MAX_LAS_HEADER_LINE
from .log import MAX_WHOLE_FILE_BYTES, UTC, Log, iso
from .read import open_log, read_log, sniff_format
from .survey import read_survey, write_survey
from .wits0 import ITEMS as WITS0_ITEMS
from .wits0 import ItemMap, format_frame
from .wits0_source import TIME_MODES as WITS0_TIME_MODES
from .wits0_source import Wits0Log, Wits0Source, open_source
from .writers import UNIT_SYSTEMS, LasWriter, Output, open_output, output_column, write_table

__all__ = [
    # reading logs
    "open_log", "read_log", "sniff_format", "Log", "CsvLog", "Follow", "iso", "UTC",
    # channels and maps
    "Channel", "ChannelMap", "parse_map", "load_map", "case_log_map", "LOG_CHANNELS", "RIG_CHANNELS",
    "SURVEY_CHANNELS", "ALIASES", "ESTIMATE_NEEDS", "SURVEY_NEEDS", "NULL_NUMBERS", "NULL_WORDS",
    # units
    "QUANTITIES", "normalise_unit", "unit_factor",
    # surveys
    "read_survey", "write_survey",
    # WITS level 0 feeds (docs/WITS0.md)
    "Wits0Source", "Wits0Log", "open_source", "ItemMap", "format_frame", "WITS0_ITEMS", "WITS0_TIME_MODES",
    # writing
    "open_output", "write_table", "output_column", "Output", "LasWriter", "UNIT_SYSTEMS",
    # limits of the readers
    "MAX_WHOLE_FILE_BYTES", "HEADER_SEARCH_LINES", "MAX_LAS_HEADER_LINE", "MAX_LAS_HEADER_ITEMS", "LAS_VERSIONS",
]
