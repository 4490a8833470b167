"""
The fleet's page: ``fleet --out DIR`` writes ``DIR/report.html`` (Bokeh, inlined).

One self-contained page that opens offline:

- a header: the flights read, failed and flagged, the flag rule, the base and the fitted
  file, the dates and the software version;
- the flagged flights, each with its reasons (the bias that flagged it and the likely
  reason; a pack's resistance);
- the trends, by date: each flight's energy bias (flagged flights in red) and Wh per km,
  and each pack's internal resistance and capacity, with hover naming the flight;
- the packs: flights, cycles, capacity and its fade, resistance and its trend, flags;
- the flights table, sortable by any column, each flight linked to its own page when
  ``--pages`` wrote them;
- the flights that could not be read, with the reason.
"""

from dataclasses import fields
import datetime
from html import escape
import math
from typing import Any, Dict, List, Mapping, Sequence, Tuple

from .fleet.results import FleetRow

#: The flights table's columns, in order (each a FleetRow field; docs/fleet.md).
TABLE_COLUMNS = ('name', 'date', 'battery', 'payload_kg', 'duration_s', 'airborne_s',
                 'distance_m', 'energy_wh', 'wh_per_km', 'mean_power_w', 'power_mape_pct',
                 'energy_bias_pct', 'hover_bias_pct', 'forward_bias_pct', 'robust_z',
                 'flagged', 'likely_reason', 'battery_resistance_mohm',
                 'battery_capacity_ah', 'battery_cycles', 'pack_flagged')


def _value(value: Any) -> Any:
    """Return a cell for Bokeh's JSON: a NaN float as None (an empty cell)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _date(text: str) -> Any:
    try:
        return datetime.datetime.strptime(text, '%Y-%m-%d')
    except (TypeError, ValueError):
        return None


def _header(rows: Sequence[FleetRow], summary: Mapping[str, Any],
            failed: Sequence[Tuple[str, str]], *, source: str, fitted: str,
            version: str) -> str:
    dates = sorted(r.date for r in rows if _date(r.date) is not None)
    facts = [('flights', f'{len(rows) + len(failed)}: {len(rows)} read, {len(failed)} '
                         f'failed, {summary.get("flagged", 0)} flagged'),
             ('flag rule', str(summary.get('flag_rule', '-'))),
             ('dates', f'{dates[0]} to {dates[-1]}' if dates else '-'),
             ('base file', source), ('fitted file', fitted),
             ('software', f'uav_power_estimator {version}')]
    cells = ''.join(f'<tr><th style="text-align:left;padding-right:1em">{escape(k)}</th>'
                    f'<td>{escape(v)}</td></tr>' for k, v in facts)
    return f'<h2>Fleet energy report</h2><table>{cells}</table>'


def flag_lines(rows: Sequence[FleetRow]) -> List[str]:
    """Return one line per flagged flight: its name, and every reason it was flagged."""
    lines = []
    for row in rows:
        reasons = []
        if row.flagged:
            reasons.append(f'{row.flagged_bias} bias (robust z {row.robust_z:+.1f})'
                           + (f': {row.likely_reason}' if row.likely_reason else ''))
        if row.battery_flagged:
            reasons.append(f'battery: {row.battery_reason}')
        if row.pack_flagged:
            reasons.append(f'pack {row.battery} flagged against its siblings')
        if reasons:
            lines.append(f'{row.name} ({row.date}): ' + '; '.join(reasons))
    return lines


def _flags_html(rows: Sequence[FleetRow], failed: Sequence[Tuple[str, str]]) -> str:
    lines = flag_lines(rows)
    items = ''.join(f'<li>{escape(line)}</li>' for line in lines) or '<li>none</li>'
    text = f'<h3>Flagged flights ({len(lines)})</h3><ul>{items}</ul>'
    if failed:
        text += (f'<h3>Flights not read ({len(failed)})</h3><ul>'
                 + ''.join(f'<li>{escape(path)}: {escape(reason)}</li>'
                           for path, reason in failed) + '</ul>')
    return text


def _packs_html(packs: Mapping[str, Mapping[str, Any]]) -> str:
    if not packs:
        return '<h3>Packs</h3><p>no flight names its pack (bag metadata battery_id)</p>'

    def number(value: Any, spec: str) -> str:
        return '-' if value is None else format(value, spec)

    head = ('<tr><th>pack</th><th>flights</th><th>cycles</th><th>capacity Ah</th>'
            '<th>fade % / 100 days</th><th>resistance mOhm</th>'
            '<th>trend mOhm / 100 days</th><th>flagged</th></tr>')
    body = ''.join(
        f'<tr><td>{escape(name)}</td><td>{p.get("flights", 0)}</td>'
        f'<td>{number(p.get("cycles"), ".2f")}</td>'
        f'<td>{number(p.get("capacity_ah"), ".2f")}</td>'
        f'<td>{number(p.get("capacity_fade_pct_per_100_days"), "+.1f")}</td>'
        f'<td>{number(p.get("resistance_mohm"), ".0f")}</td>'
        f'<td>{number(p.get("resistance_trend_mohm_per_100_days"), "+.1f")}</td>'
        f'<td>{escape("; ".join(p.get("reasons", [])) or "no")}</td></tr>'
        for name, p in sorted(packs.items()))
    return f'<h3>Packs</h3><table border="1" cellpadding="3">{head}{body}</table>'


def _trend(title: str, ylabel: str, points: Sequence[Tuple[Any, float, str, bool]]) -> Any:
    """Return a scatter by date: (date, value, label, flagged) per point, with hover."""
    from bokeh.models import ColumnDataSource, HoverTool
    from bokeh.plotting import figure
    fig = figure(title=title, height=260, sizing_mode='stretch_width', x_axis_type='datetime',
                 x_axis_label='date', y_axis_label=ylabel,
                 tools='pan,wheel_zoom,box_zoom,reset,save')
    for flagged, colour, label in ((False, '#1f77b4', 'flight'), (True, '#d62728', 'flagged')):
        chosen = [p for p in points if p[3] == flagged]
        if chosen:
            fig.scatter('x', 'y', source=ColumnDataSource(
                {'x': [p[0] for p in chosen], 'y': [p[1] for p in chosen],
                 'name': [p[2] for p in chosen]}), size=7, color=colour, legend_label=label)
    fig.add_tools(HoverTool(tooltips=[('', '@name'), ('value', '@y{0.00}'),
                                      ('date', '@x{%F}')], formatters={'@x': 'datetime'}))
    return fig


def _trends(rows: Sequence[FleetRow], packs: Mapping[str, Mapping[str, Any]]) -> List[Any]:
    def by_flight(field: str) -> List[Tuple[Any, float, str, bool]]:
        out = []
        for row in rows:
            value, when = getattr(row, field), _date(row.date)
            if when is not None and isinstance(value, float) and math.isfinite(value):
                out.append((when, value, row.name, bool(row.flagged)))
        return out

    def by_pack(key: str) -> List[Tuple[Any, float, str, bool]]:
        out = []
        for name, pack in packs.items():
            for date, value in (pack.get(key) or {}).items():
                when = _date(date)
                if when is not None and value is not None:
                    out.append((when, float(value), name, bool(pack.get('flagged'))))
        return out

    return [_trend('energy bias against the fleet model, by flight', '%',
                   by_flight('energy_bias_pct')),
            _trend('energy per km flown, by flight', 'Wh/km', by_flight('wh_per_km')),
            _trend("each pack's internal resistance, by date", 'mOhm',
                   by_pack('resistance_mohm_by_date')),
            _trend("each pack's capacity, by date", 'Ah', by_pack('capacity_ah_by_date'))]


def _table(rows: Sequence[FleetRow], pages: Mapping[str, str]) -> Any:
    from bokeh.models import ColumnDataSource
    from bokeh.models.widgets import (
        DataTable, HTMLTemplateFormatter, NumberFormatter, StringFormatter, TableColumn)
    data: Dict[str, List[Any]] = {key: [_value(getattr(r, key)) for r in rows]
                                  for key in TABLE_COLUMNS}
    number = NumberFormatter(format='0.00', nan_format='', null_format='')
    text = StringFormatter(nan_format='', null_format='')
    data['page'] = [pages.get(r.name, '') for r in rows]
    link = HTMLTemplateFormatter(template='<% if (page) { %><a href="<%= page %>">'
                                          '<%= value %></a><% } else { %><%= value %><% } %>')
    floats = {f.name for f in fields(FleetRow) if f.type in (float, 'float')}
    columns = [TableColumn(field='name', title='flight', formatter=link)] + [
        TableColumn(field=key, title=key, formatter=number if key in floats else text)
        for key in TABLE_COLUMNS[1:]]
    return DataTable(source=ColumnDataSource(data), columns=columns, sortable=True,
                     sizing_mode='stretch_width', height=min(640, 40 + 28 * len(rows)))


def fleet_page_html(rows: Sequence[FleetRow], summary: Mapping[str, Any],
                    failed: Sequence[Tuple[str, str]], *, source: str, fitted: str,
                    version: str, pages: Mapping[str, str]) -> str:
    """
    Return the fleet's page.

    :param rows: the flights read (flights.csv's rows).
    :param summary: the fit report's ``fleet.summary``.
    :param failed: (path, reason) of each flight not read.
    :param source: the base parameter file.
    :param fitted: the fitted file written beside the page.
    :param version: the software's version.
    :param pages: each flight's page, by flight name, relative to the page (none: no link).
    """
    from bokeh.embed import file_html
    from bokeh.layouts import column
    from bokeh.models.widgets import Div
    from bokeh.resources import INLINE
    packs = summary.get('packs') or {}
    parts = [Div(text=_header(rows, summary, failed, source=source, fitted=fitted,
                              version=version)),
             Div(text=_flags_html(rows, failed)), *_trends(rows, packs),
             Div(text=_packs_html(packs)), Div(text='<h3>Flights</h3>'), _table(rows, pages)]
    return file_html(column(*parts, sizing_mode='stretch_width'), INLINE,
                     title='fleet energy report')


__all__ = ['fleet_page_html', 'flag_lines', 'TABLE_COLUMNS']
