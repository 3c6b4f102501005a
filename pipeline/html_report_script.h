#pragma once
// The report page's inline style sheet and script (issue 20). The page is also checked as XML,
// which an inline script can only pass without CDATA sections when it holds no '<' and no '&':
// comparisons are written with '>', conjunctions as nested ifs, and '&' as a character code.
// The script only filters, sorts and pages rows that are already in the HTML, so the page reads
// the same with scripts off; it fetches nothing.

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
#pairs { font-size: 12px; }
#pairs td.text { max-width: 28em; white-space: pre-wrap; }
#pairs tr.wrong td { background: #fdf0f0; }
#pairs tr.ok td { background: #f3faf3; }
#pager button { margin: 0 0.4em; }
)css";

inline constexpr const char* kReportScript = R"js(
(function () {
  'use strict';
  var table = document.getElementById('pairs');
  var body = table.tBodies[0];
  var rows = Array.prototype.slice.call(body.rows);
  rows.forEach(function (r, i) { r.setAttribute('data-index', String(i)); });
  var form = document.getElementById('filters');
  var shown = document.getElementById('shown');
  var pageLabel = document.getElementById('page');
  var pageSize = parseInt(table.getAttribute('data-page-size'), 10) || 20000;
  var page = 1;
  var names = ['exp', 'system', 'subset', 'gold', 'pred', 'family', 'errors', 'sort'];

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

  function matches(r, f) {
    var d = r.dataset;
    if (f.exp) { if (d.exp !== f.exp) return false; }
    if (f.system) { if (d.system !== f.system) return false; }
    if (f.subset) { if (d.subsets.indexOf(' ' + f.subset + ' ') === -1) return false; }
    if (f.gold) { if (d.gold !== f.gold) return false; }
    if (f.pred) { if (d.pred !== f.pred) return false; }
    if (f.family) { if (d.family !== f.family) return false; }
    if (f.errors === '1') { if (d.gold === d.pred) return false; }
    return true;
  }

  // Rows without a confidence (the rule checker's) go last in either order.
  function byConfidence(sign) {
    return function (a, b) {
      var x = parseFloat(a.dataset.conf);
      var y = parseFloat(b.dataset.conf);
      var ia = parseInt(a.getAttribute('data-index'), 10);
      var ib = parseInt(b.getAttribute('data-index'), 10);
      if (isNaN(x)) { return isNaN(y) ? ia - ib : 1; }
      if (isNaN(y)) return -1;
      return x === y ? ia - ib : sign * (x - y);
    };
  }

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
    rows.forEach(function (r) { r.hidden = true; });
    hit.forEach(function (r, i) {
      if (i >= first) { if (last > i) r.hidden = false; }
      fragment.appendChild(r);
    });
    rows.forEach(function (r) { if (r.hidden) fragment.appendChild(r); });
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
  document.documentElement.setAttribute('data-report-script', 'ready');
})();
)js";

}  // namespace cohex::pipeline
