// Run in the rendered report (headless Chromium, --dump-dom): checks each chart's drawing and
// writes what it found as JSON into a pre element with the id dom-check, for tests/report.rs.
(function () {
  var problems = [];
  var tol = 1.5;
  var within = function (b, a, slack) {
    return b.x >= a.x - slack && b.y >= a.y - slack &&
      b.x + b.width <= a.x + a.width + slack && b.y + b.height <= a.y + a.height + slack;
  };
  var overlap = function (a, b) {
    return a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
  };
  var svgs = document.querySelectorAll('svg');
  var charts = 0, data = 0, legends = 0, texts = 0, minFont = 1e9;
  svgs.forEach(function (svg, i) {
    var scale = svg.getBoundingClientRect().width / svg.width.baseVal.value;
    svg.querySelectorAll('text').forEach(function (t) {
      var px = parseFloat(getComputedStyle(t).fontSize) * scale;
      texts++;
      minFont = Math.min(minFont, px);
      if (px < 12 - 0.01) problems.push('svg ' + i + ': text "' + t.textContent + '" at ' + px.toFixed(1) + ' px');
    });
    var legend = svg.querySelector('g.legend');
    var area = svg.querySelector('.plot-area');
    if (legend) legends++;
    if (!area) return;
    charts++;
    var a = area.getBoundingClientRect();
    var r = ['data-x0', 'data-x1', 'data-y0', 'data-y1'].map(function (k) { return parseFloat(area.getAttribute(k)); });
    if (!(r[0] < r[1] && r[2] < r[3])) problems.push('svg ' + i + ': empty axis range ' + r);
    var lb = legend ? legend.getBoundingClientRect() : null;
    if (lb && overlap(lb, a)) problems.push('svg ' + i + ': the legend overlaps the plot area');
    svg.querySelectorAll('.data').forEach(function (d) {
      data++;
      var b = d.getBoundingClientRect();
      // A dot is drawn at its value: one on the axis line (a zero of a quantity that is never
      // negative) reaches past it by its radius.
      var slack = tol + (d.tagName === 'circle' ? parseFloat(d.getAttribute('r') || 0) * scale : 0);
      if (!within(b, a, slack)) problems.push('svg ' + i + ': a ' + d.tagName + ' lies outside the plot area (' + [b.x, b.y, b.width, b.height].map(Math.round) + ' not in ' + [a.x, a.y, a.width, a.height].map(Math.round) + ')');
      if (lb && overlap(lb, b)) problems.push('svg ' + i + ': the legend covers a ' + d.tagName);
      if (d.tagName !== 'rect' && !d.querySelector('title')) problems.push('svg ' + i + ': a ' + d.tagName + ' without a hover title');
    });
  });
  document.querySelectorAll('body *').forEach(function (e) {
    if (e.closest('svg') || !e.childNodes.length) return;
    var own = Array.prototype.some.call(e.childNodes, function (n) { return n.nodeType === 3 && n.textContent.trim(); });
    if (!own) return;
    var px = parseFloat(getComputedStyle(e).fontSize);
    minFont = Math.min(minFont, px);
    if (px < 12) problems.push(e.tagName + ' "' + e.textContent.slice(0, 30) + '" at ' + px + ' px');
  });
  // Each verdict panel's interval as drawn, px: a change must be readable on its own scale.
  var intervals = {};
  document.querySelectorAll('.verdict-panel').forEach(function (p) {
    var w = p.querySelector('path.data');
    if (w) intervals[p.getAttribute('data-line')] = w.getBoundingClientRect().width;
  });
  // Every chart's axis ranges with its text, to tell a positive quantity's axis by its title.
  var axes = [];
  svgs.forEach(function (svg) {
    var area = svg.querySelector('.plot-area');
    if (!area) return;
    axes.push({
      x0: parseFloat(area.getAttribute('data-x0')), y0: parseFloat(area.getAttribute('data-y0')),
      text: Array.prototype.map.call(svg.querySelectorAll('text'), function (t) { return t.textContent; }).join(' | ')
    });
  });
  var sections = Array.prototype.map.call(document.querySelectorAll('section'), function (s) { return s.id; });
  var firstFigure = document.querySelector('figure');
  var out = document.createElement('pre');
  out.id = 'dom-check';
  out.textContent = JSON.stringify({
    sections: sections,
    first_figure_in: firstFigure ? firstFigure.closest('section').id : null,
    svgs: svgs.length, charts: charts, data: data, legends: legends, texts: texts,
    min_font_px: minFont, problems: problems.slice(0, 50), problem_count: problems.length,
    verdict_intervals_px: intervals, axes: axes
  });
  document.body.appendChild(out);
})();
