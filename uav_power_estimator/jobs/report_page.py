"""
A flight's energy report as one self-contained, interactive HTML page (Bokeh, inlined).

Bokeh's JavaScript and every figure's data are written into the page: it fetches nothing,
and opens offline. The time plots share one time axis (zoom one, the others follow).
Each series is cut to at most :data:`MAX_POINTS` points for display (every k-th row), so a
long flight's page stays small; the energy by phase is computed on every row.

The page (:func:`flight_page`):

- a header: the flight, its date, the airframe file with its model and where its fit came
  from, the payload and the software version;
- the power: predicted, adapted and measured, the phases shaded;
- the energy by phase: Wh, Wh per km and Wh per minute;
- the time and range left as the node would have said them, beside what the flight
  really had left (:mod:`.report_data`);
- with a mission: the energy to finish beside the energy the flight then drew to
  touchdown, and the return margin, the rows where it would have said "return now"
  marked, and the plan's energy beside the flight's, leg by leg;
- the battery voltage, and under the cutoff rule the cutoff, and the resistance in force
  beside the one the flight's current steps measure;
- the track from above (local east and north of home), coloured by the measured power.
"""

import datetime
from importlib import metadata
import math
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from .report_data import FlightReport, PHASES
from ..core.atomic import atomic_output
from ..core.config import ModelConfig

#: A displayed series has at most this many points.
MAX_POINTS = 4000
#: The shade of each phase.
PHASE_COLOURS = {'take-off': '#9ecae1', 'climb': '#c6dbef', 'cruise': '#e5f5e0',
                 'hover': '#fee6ce', 'descent': '#fdd0a2', 'landing': '#fdae6b'}


def _thin(*arrays: np.ndarray) -> List[np.ndarray]:
    """Return every k-th element of each array, at most :data:`MAX_POINTS`."""
    size = arrays[0].size if arrays else 0
    step = max(1, math.ceil(size / MAX_POINTS))
    return [np.asarray(a)[::step] for a in arrays]


def _clean(values: np.ndarray) -> List[Any]:
    """Return values for Bokeh's JSON: NaN as NaN is drawn as a gap."""
    return [float(v) for v in values]


def software_version() -> str:
    """Return this package's installed version ('unknown' when not installed)."""
    try:
        return metadata.version('uav_power_estimator')
    except metadata.PackageNotFoundError:
        return 'unknown'


def header_html(report: FlightReport, config: ModelConfig, source: str,
                fit: Optional[str] = None) -> str:
    """
    Return the page's header: what flew, with what file, model and software.

    :param fit: where the file's fit came from (None: the file's own header comments).
    """
    from html import escape
    t = report.columns['stamp_s']
    date = (datetime.datetime.fromtimestamp(float(t[0]), datetime.timezone.utc)
            .strftime('%Y-%m-%d %H:%M UTC') if t.size and t[0] > 1e9 else 'unknown')
    if fit is None and source and Path(source).is_file():
        lines = [line[1:].strip() for line in Path(source).read_text(encoding='utf-8')
                 .splitlines()[:8] if line.startswith('#')]
        fit = ' '.join(lines)
    model = (f'{config.model.coefficients} coefficients, vertical variant '
             f'{config.vertical_variant}')
    rows = [('flight', str(report.path)), ('date', date), ('airframe file', source or '-'),
            ('model', model), ('fit', fit or '-'),
            ('payload', f'{config.airframe.payload_kg:g} kg'),
            ('usable energy', 'cutoff rule' if math.isfinite(report.cutoff_v)
             else 'reserve rule'),
            ('software', f'uav_power_estimator {software_version()}')]
    cells = ''.join(f'<tr><th style="text-align:left;padding-right:1em">{escape(k)}</th>'
                    f'<td>{escape(v)}</td></tr>' for k, v in rows)
    return f'<h2>Flight energy report</h2><table>{cells}</table>'


def phase_table_html(report: FlightReport) -> str:
    """Return the energy by phase as an HTML table."""
    rows = []
    for name in PHASES:
        entry = report.phases.get(name)
        if entry is None:
            continue
        km = entry['distance_m'] / 1000.0
        minutes = entry['duration_s'] / 60.0
        per_km = f'{entry["energy_wh"] / km:.1f}' if km > 0.01 else '-'
        per_min = f'{entry["energy_wh"] / minutes:.2f}' if minutes > 0.01 else '-'
        rows.append(f'<tr><td>{name}</td><td>{entry["duration_s"]:.0f}</td>'
                    f'<td>{entry["distance_m"]:.0f}</td><td>{entry["energy_wh"]:.2f}</td>'
                    f'<td>{per_km}</td><td>{per_min}</td></tr>')
    head = ('<tr><th>phase</th><th>s</th><th>m</th><th>Wh</th><th>Wh/km</th>'
            '<th>Wh/min</th></tr>')
    return f'<h3>Energy by phase</h3><table border="1" cellpadding="3">{head}{"".join(rows)}' \
           '</table>'


def flight_layout(report: FlightReport, config: ModelConfig, source: str,
                  fit: Optional[str] = None) -> Any:
    """Return the page's Bokeh layout (``fit``: as :func:`header_html`)."""
    from bokeh.layouts import column
    from bokeh.models import ColumnDataSource, HoverTool, LinearColorMapper
    from bokeh.models.annotations import BoxAnnotation, ColorBar, Span
    from bokeh.models.widgets import Div
    from bokeh.palettes import Viridis256
    from bokeh.plotting import figure

    c = report.columns
    t0 = float(c['stamp_s'][0]) if c['stamp_s'].size else 0.0
    t = c['stamp_s'] - t0
    tools = 'xpan,xwheel_zoom,box_zoom,reset,save'

    def time_figure(title: str, ylabel: str, x_range: Any = None) -> Any:
        kwargs = {'x_range': x_range} if x_range is not None else {}
        fig = figure(title=title, height=260, sizing_mode='stretch_width', tools=tools,
                     x_axis_label='time since the first battery message (s)',
                     y_axis_label=ylabel, **kwargs)
        fig.add_tools(HoverTool(tooltips=[('t', '@x{0.0} s'), ('value', '@y{0.00}')]))
        return fig

    def line(fig: Any, x: np.ndarray, y: np.ndarray, label: str, colour: str,
             dash: str = 'solid') -> None:
        x, y = _thin(x, y)
        fig.line('x', 'y', source=ColumnDataSource({'x': _clean(x), 'y': _clean(y)}),
                 legend_label=label, color=colour, line_dash=dash, line_width=1.5)

    power = time_figure('power', 'W')
    for name, label, colour in (('predicted_power_w', 'predicted', '#1f77b4'),
                                ('adapted_power_w', 'adapted (learned)', '#ff7f0e'),
                                ('measured_power_w', 'measured', '#2ca02c')):
        line(power, t, c[name], label, colour)
    _shade_phases(power, t, report.phase, BoxAnnotation)
    power.legend.click_policy = 'hide'

    left = time_figure('time left: as published, and what the flight really had', 's',
                       power.x_range)
    line(left, t, c['time_remaining_s'], 'published time remaining', '#1f77b4')
    line(left, t, report.actual_time_left_s, 'usable / power of the next 60 s', '#2ca02c',
         'dashed')
    ranged = time_figure('range left, as published', 'm', power.x_range)
    line(ranged, t, c['range_remaining_m'], 'published range remaining', '#1f77b4')
    figures: List[Any] = [Div(text=header_html(report, config, source, fit)), power,
                          Div(text=phase_table_html(report)), left, ranged]
    if 'mission_energy_remaining_wh' in c:
        figures += _mission_figures(report, t, time_figure, line, Span)
    volts = time_figure('battery', 'V', power.x_range)
    vt, vv = report.voltage
    line(volts, vt - t0, vv, 'voltage', '#1f77b4')
    if math.isfinite(report.cutoff_v):
        volts.add_layout(Span(location=report.cutoff_v, dimension='width',
                              line_color='red', line_dash='dashed'))
        finite = vv[np.isfinite(vv)]
        if finite.size:  # the cutoff in view
            volts.y_range.start = min(report.cutoff_v, float(finite.min())) - 0.5
            volts.y_range.end = float(finite.max()) + 0.5
        line(volts, t, c['voltage_at_landing_v'], 'voltage at touchdown (predicted)',
             '#ff7f0e', 'dashed')
        resistance = time_figure('internal resistance', 'ohm', power.x_range)
        line(resistance, t, c['internal_resistance_ohm'], 'R0 in force', '#9467bd')
        line(resistance, t, c['internal_resistance_measured_ohm'],
             "R0 as the flight's current steps measure it", '#8c564b', 'dashed')
        figures += [volts, resistance]
    else:
        figures.append(volts)
    pt, east, north, _up = report.track
    if pt.size:
        watts = np.interp(pt, c['stamp_s'], np.nan_to_num(c['measured_power_w']))
        pt, east, north, watts = _thin(pt, east, north, watts)
        mapper = LinearColorMapper(palette=Viridis256, low=float(np.min(watts)),
                                   high=float(np.max(watts)))
        track = figure(title='track from above (local east and north of home)', height=420,
                       width=520, match_aspect=True, x_axis_label='east (m)',
                       y_axis_label='north (m)', tools='pan,wheel_zoom,box_zoom,reset,save')
        track.scatter('x', 'y', source=ColumnDataSource({'x': _clean(east),
                                                         'y': _clean(north),
                                                         'w': _clean(watts)}),
                      size=4, color={'field': 'w', 'transform': mapper})
        track.add_layout(ColorBar(color_mapper=mapper, title='W'), 'right')
        figures.append(track)
    return column(*figures, sizing_mode='stretch_width')


def _shade_phases(fig: Any, t: np.ndarray, phase: np.ndarray, box: Any) -> None:
    """Shade each run of one phase in the air."""
    if not t.size:
        return
    start = 0
    for k in range(1, t.size + 1):
        if k == t.size or phase[k] != phase[start]:
            name = PHASES[int(phase[start])]
            if name in PHASE_COLOURS:
                fig.add_layout(box(left=float(t[start]), right=float(t[k - 1]),
                                   fill_color=PHASE_COLOURS[name], fill_alpha=0.5,
                                   level='underlay'))
            start = k


def _mission_figures(report: FlightReport, t: np.ndarray, time_figure: Any, line: Any,
                     span: Any) -> List[Any]:
    """Return the mission's plots: the energy to finish, and the return margin."""
    c = report.columns
    to_end = (report.energy_j[-1] - report.energy_j) / 3600.0
    finish = time_figure('the energy to finish the mission', 'Wh')
    line(finish, t, c['mission_energy_remaining_wh'], 'published mission/energy_remaining',
         '#1f77b4')
    line(finish, t, to_end, 'what the flight then drew to touchdown', '#2ca02c', 'dashed')
    margin = time_figure('return margin (usable less the return bound)', 'Wh')
    line(margin, t, c['return_margin_wh'], 'endurance/return_margin', '#1f77b4')
    margin.add_layout(span(location=0.0, dimension='width', line_color='red'))
    below = np.nonzero(c['return_margin_wh'] < 0.0)[0]
    if below.size:
        margin.scatter(_clean(t[below]), _clean(c['return_margin_wh'][below]), color='red',
                       size=5, legend_label='"return now"')
    figures = [finish, margin]
    if report.legs:
        figures.append(_leg_figure(report.legs))
    return figures


def _leg_figure(legs: Sequence[Dict[str, Any]]) -> Any:
    """Return the plan's energy beside the flight's, leg by leg (bars, with hover)."""
    from bokeh.models import ColumnDataSource, HoverTool
    from bokeh.plotting import figure
    from bokeh.transform import dodge
    keys = ('leg', 'kind', 'item', 'planned_wh', 'flown_wh', 'planned_s', 'flown_s')
    source = ColumnDataSource({key: [leg[key] for leg in legs] for key in keys})
    planned = sum(leg['planned_wh'] for leg in legs)
    flown = sum(leg['flown_wh'] for leg in legs)
    fig = figure(title=f'energy by leg: planned {planned:.1f} Wh, flown {flown:.1f} Wh',
                 height=280, sizing_mode='stretch_width', x_axis_label="plan's leg",
                 y_axis_label='Wh', tools='xpan,xwheel_zoom,box_zoom,reset,save')
    fig.vbar(x=dodge('leg', -0.2), top='planned_wh', width=0.38, source=source,
             color='#1f77b4', legend_label='planned (plan)')
    fig.vbar(x=dodge('leg', 0.2), top='flown_wh', width=0.38, source=source,
             color='#2ca02c', legend_label='flown (measured on that leg)')
    fig.add_tools(HoverTool(tooltips=[('leg', '@leg (@kind, item @item)'),
                                      ('planned', '@planned_wh{0.00} Wh in @planned_s{0} s'),
                                      ('flown', '@flown_wh{0.00} Wh in @flown_s{0} s')]))
    return fig


def write_flight_page(report: FlightReport, config: ModelConfig, path: Union[str, Path], *,
                      source: str, option: str = '--html', fit: Optional[str] = None) -> int:
    """Write the flight's page (atomically); return its size in bytes."""
    from bokeh.embed import file_html
    from bokeh.resources import INLINE
    html = file_html(flight_layout(report, config, source, fit), INLINE,
                     title=f'{report.path.name}: flight energy report')
    with atomic_output(path, option=option) as stream:
        stream.write(html)
    return len(html.encode('utf-8'))


def index_html(entries: Sequence[Dict[str, Any]]) -> str:
    """Return the page that lists several flights' pages, sortable by any column."""
    from bokeh.embed import file_html
    from bokeh.models import ColumnDataSource
    from bokeh.models.widgets import DataTable, Div, HTMLTemplateFormatter, TableColumn
    from bokeh.layouts import column
    from bokeh.resources import INLINE
    keys = ('flight', 'duration_s', 'energy_wh', 'power_mape_pct')
    source = ColumnDataSource({key: [e[key] for e in entries] for key in keys + ('page',)})
    link = HTMLTemplateFormatter(template='<a href="<%= page %>"><%= value %></a>')
    columns = [TableColumn(field='flight', title='flight', formatter=link)] + [
        TableColumn(field=key, title=key) for key in keys[1:]]
    table = DataTable(source=source, columns=columns, sortable=True,
                      sizing_mode='stretch_width', height=min(600, 40 + 28 * len(entries)))
    return file_html(column(Div(text=f'<h2>Flight energy reports: {len(entries)} '
                                     'flights</h2>'), table, sizing_mode='stretch_width'),
                     INLINE, title='flight energy reports')


__all__ = ['flight_layout', 'header_html', 'index_html', 'MAX_POINTS', 'phase_table_html',
           'software_version', 'write_flight_page']
