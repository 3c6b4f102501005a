#pragma once
// The report page's inline style sheet and script. The page is also checked as XML,
// which an inline script can only pass without CDATA sections when it holds no '<' and no '&':
// comparisons are written with '>', conjunctions as nested ifs, and '&' as a character code.
// Every row is in the HTML inside <noscript>, so the page reads the same with scripts off; with
// scripts on the script builds only the shown page of rows from the page's JSON data block
// (html_report.cpp's browser_data) and filters, sorts and pages over that data. It fetches
// nothing.

#include <string>

namespace cohex::pipeline {

inline constexpr const char* kReportCss = R"css(
body { font-family: "DejaVu Sans", Arial, Helvetica, sans-serif; margin: 1.5em; color: #1a1a1a;
  font-size: 14px; }
h1 { margin-bottom: 0.2em; }
h2 { border-bottom: 2px solid #4e79a7; padding-bottom: 0.2em; margin-top: 2em; }
p.meta, p.note { color: #555555; }
nav ul { list-style: none; padding: 0; display: flex; flex-wrap: wrap; gap: 1.2em; }
table { border-collapse: collapse; margin: 0.8em 0 1.4em 0; }
caption { text-align: left; font-weight: bold; padding: 0.3em 0; }
th, td { border: 1px solid #d0d0d0; padding: 0.25em 0.55em; text-align: left;
  vertical-align: top; }
th { background: #f1f4f8; }
tr.paper td { color: #6b4a1f; background: #fff8ef; }
td.path { font-family: monospace; font-size: 12px; }
figure.chart { margin: 0.6em 0; display: inline-block; vertical-align: top; }
figure.chart svg { max-width: 100%; height: auto; }
figcaption { color: #555555; font-size: 12px; max-width: 60em; }
div.grid { display: flex; flex-wrap: wrap; gap: 0.5em; }
div.grid figure.chart svg { width: 330px; height: auto; }
pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; font-size: 12px; }
form.filters { display: flex; flex-wrap: wrap; gap: 1em; margin: 0.6em 0; }
/* The error browser is the bulk of a large page: laid out only once scrolled to (a
   10-system, 3-seed page, 10 920 rows, loaded in a third of the time on the 2-core machine). */
#errors { content-visibility: auto; contain-intrinsic-size: auto 20000px; }
table.pairs { font-size: 12px; }
table.pairs td.text { max-width: 28em; white-space: pre-wrap; }
table.pairs tr.wrong td { background: #fdf0f0; }
table.pairs tr.ok td { background: #f3faf3; }
table.pairs td.pred.wrong { background: #fdf0f0; }
table.pairs td.pred.ok { background: #f3faf3; }
#pager button { margin: 0 0.4em; }
div.scalars { display: flex; flex-wrap: wrap; gap: 0.5em; }
p.smoothing input { vertical-align: middle; width: 14em; }
)css";

// The error browser's script, in named parts: one function expression (kReportScriptOpen ...
// kReportScriptClose) around the parts below, joined in this order by report_script().
inline constexpr const char* kReportScriptOpen = "\n(function () {\n  'use strict';";
inline constexpr const char* kReportScriptClose = "})();\n";

// The data block read into one entry per row of the scripts-off table.
inline constexpr const char* kReportScriptRows = R"js(
  var data = JSON.parse(document.getElementById('pairs-data').textContent);
  var table = document.getElementById('pairs');
  var body = table.tBodies[0];
  var form = document.getElementById('filters');
  var shown = document.getElementById('shown');
  var pageLabel = document.getElementById('page');
  var pageSize = parseInt(table.getAttribute('data-page-size'), 10) || 20000;
  var page = 1;
  var names = ['exp', 'system', 'subset', 'gold', 'pred', 'family', 'errors', 'sort'];
  var several = data.exps.length > 1;

  // One entry per row, in the order of the scripts-off table: experiment, run, pair.
  var rows = [];
  data.exps.forEach(function (e, ei) {
    e.runs.forEach(function (r) {
      e.pairs.forEach(function (p, k) {
        rows.push({exp: String(ei + 1), run: r, pair: p, k: k, pred: r.pred.charAt(k),
          conf: r.conf[k], index: rows.length});
      });
    });
  });
)js";

// The filters: from the address and the form, and whether a row matches them.
inline constexpr const char* kReportScriptFilters = R"js(
  // Filters from the address: ?system=BERT or #system=BERT, joined by the character 38.
  function addressParams() {
    var out = {};
    var sep = String.fromCharCode(38);
    var text = location.search.replace(/^\?/, '') + sep + location.hash.replace(/^#/, '');
    text.split(sep).forEach(function (part) {
      if (!part) return;
      var at = part.indexOf('=');
      if (at === -1) return;
      var key = decodeURIComponent(part.slice(0, at));
      out[key] = decodeURIComponent(part.slice(at + 1).replace(/\+/g, ' '));
    });
    return out;
  }

  function value(name) {
    var el = form.elements[name];
    return el ? el.value : '';
  }

  // pair: [task type, premise type, family, source, in train, gold, subsets, premise, hypothesis]
  function matches(r, f) {
    var p = r.pair;
    if (f.exp) { if (r.exp !== f.exp) return false; }
    if (f.system) { if (r.run.system !== f.system) return false; }
    if (f.subset) { if (p[6].indexOf(' ' + f.subset + ' ') === -1) return false; }
    if (f.gold) { if (p[5] !== f.gold) return false; }
    if (f.pred) { if (r.pred !== f.pred) return false; }
    if (f.family) { if (p[2] !== f.family) return false; }
    if (f.errors === '1') { if (p[5] === r.pred) return false; }
    return true;
  }
)js";

// A row of the shown page, built as the scripts-off table has it.
inline constexpr const char* kReportScriptRowElements = R"js(
  // Rows without a confidence (the rule checker's) go last in either order.
  function byConfidence(sign) {
    return function (a, b) {
      var x = a.conf;
      var y = b.conf;
      if (x === null) { return y === null ? a.index - b.index : 1; }
      if (y === null) return -1;
      return x === y ? a.index - b.index : sign * (x - y);
    };
  }

  function cell(tr, text, cls) {
    var td = document.createElement('td');
    if (cls) td.className = cls;
    td.textContent = text;
    tr.appendChild(td);
  }

  // The row as the scripts-off table has it, with the data-* attributes the tests read.
  function rowElement(r) {
    var p = r.pair;
    var probs = r.run.probs[r.k];
    var conf = r.conf === null ? '' : r.conf.toFixed(4);
    var tr = document.createElement('tr');
    tr.className = 'pair ' + (r.pred === p[5] ? 'ok' : 'wrong');
    tr.setAttribute('data-exp', r.exp);
    tr.setAttribute('data-system', r.run.system);
    tr.setAttribute('data-gold', p[5]);
    tr.setAttribute('data-pred', r.pred);
    tr.setAttribute('data-family', p[2]);
    tr.setAttribute('data-conf', conf);
    if (several) cell(tr, r.exp);
    cell(tr, r.run.system);
    cell(tr, String(r.run.seed));
    cell(tr, String(r.k + 1));
    cell(tr, p[0]);
    cell(tr, p[1]);
    cell(tr, p[2]);
    cell(tr, p[3]);
    cell(tr, p[4] ? 'yes' : 'no');
    cell(tr, p[5]);
    cell(tr, r.pred);
    cell(tr, probs === null ? '–' : 'C ' + probs[0].toFixed(2) + ' · E ' +
        probs[1].toFixed(2) + ' · N ' + probs[2].toFixed(2));
    cell(tr, conf || '–');
    cell(tr, p[7], 'text');
    cell(tr, p[8], 'text');
    return tr;
  }
)js";

// Filtering, sorting and paging on every change, and the wiring of the form and buttons.
inline constexpr const char* kReportScriptPaging = R"js(
  // Only the shown page of rows becomes DOM: a large page's cost is its DOM, not this loop.
  function apply() {
    var f = {};
    names.forEach(function (n) { f[n] = value(n); });
    var hit = rows.filter(function (r) { return matches(r, f); });
    if (f.sort === 'conf-desc') hit.sort(byConfidence(-1));
    if (f.sort === 'conf-asc') hit.sort(byConfidence(1));
    var pages = Math.max(1, Math.ceil(hit.length / pageSize));
    if (page > pages) page = pages;
    if (1 > page) page = 1;
    var first = (page - 1) * pageSize;
    var last = Math.min(hit.length, first + pageSize);
    var fragment = document.createDocumentFragment();
    hit.slice(first, last).forEach(function (r) { fragment.appendChild(rowElement(r)); });
    body.textContent = '';
    body.appendChild(fragment);
    shown.setAttribute('data-matching', String(hit.length));
    shown.textContent = hit.length + ' of ' + rows.length + ' rows match' +
        (hit.length ? '; showing ' + (first + 1) + '–' + last : '');
    pageLabel.textContent = 'page ' + page + ' of ' + pages;
    document.getElementById('prev').disabled = page === 1;
    document.getElementById('next').disabled = page === pages;
  }

  var params = addressParams();
  names.forEach(function (n) {
    if (params.hasOwnProperty(n)) { if (form.elements[n]) form.elements[n].value = params[n]; }
  });
  if (params.hasOwnProperty('page')) page = parseInt(params.page, 10) || 1;
  if (params.hasOwnProperty('size')) pageSize = parseInt(params.size, 10) || pageSize;
  form.addEventListener('change', function () { page = 1; apply(); });
  document.getElementById('prev').addEventListener('click', function () { page -= 1; apply(); });
  document.getElementById('next').addEventListener('click', function () { page += 1; apply(); });
  apply();
  document.getElementById('browser').hidden = false;
  // How long the page took from navigation to its first rows (pipeline/html_report_bench.sh).
  document.documentElement.setAttribute('data-report-ms', performance.now().toFixed(0));
  document.documentElement.setAttribute('data-report-script', 'ready');
)js";

// The error browser's whole script, as the page holds it.
inline std::string report_script() {
  return std::string(kReportScriptOpen) + kReportScriptRows + kReportScriptFilters +
         kReportScriptRowElements + kReportScriptPaging + kReportScriptClose;
}

// A training run's smoothing slider: on every move, each chart's smoothed line (polyline.smooth)
// is recomputed from its raw line (polyline.raw, the same group) with TensorBoard's debiased
// exponential moving average (html_report.h's ema_smoothed). The charts' y axes are linear, so
// the average of the drawn positions is the drawn position of the average.
inline constexpr const char* kSmoothingScript = R"js(
(function () {
  'use strict';
  function smoothed(values, weight) {
    var last = 0;
    return values.map(function (v, k) {
      last = last * weight + (1 - weight) * v;
      var debias = 1 - Math.pow(weight, k + 1);
      return debias > 0 ? last / debias : v;
    });
  }
  document.querySelectorAll('section.training').forEach(function (section) {
    var slider = section.querySelector('input.smoothing');
    var shown = section.querySelector('output.smoothing');
    function apply() {
      var weight = parseFloat(slider.value);
      shown.textContent = weight.toFixed(2);
      section.querySelectorAll('polyline.raw').forEach(function (raw) {
        var line = raw.parentNode.querySelector('polyline.smooth');
        if (!line) return;
        var points = raw.getAttribute('points').trim().split(/\s+/).map(function (p) {
          return p.split(',').map(Number);
        });
        var ys = smoothed(points.map(function (p) { return p[1]; }), weight);
        line.setAttribute('points', points.map(function (p, k) {
          return p[0].toFixed(1) + ',' + ys[k].toFixed(1);
        }).join(' '));
      });
    }
    slider.addEventListener('input', apply);
    slider.parentNode.parentNode.hidden = false;
    apply();
  });
  document.documentElement.setAttribute('data-smoothing-script', 'ready');
})();
)js";

}  // namespace cohex::pipeline
