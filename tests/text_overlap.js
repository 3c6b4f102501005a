// Finds pieces of text that overlap other text on the page it is injected into
// (tests/text_overlap.h). A piece of text is a line fragment of an HTML text node
// (Range.getClientRects()) or a whole SVG <text> element with its <tspan>s
// (getBoundingClientRect()); each box is cut to the ancestors that clip it (overflow other than
// visible), and one cut away entirely or not drawn (a closed <details>, display: none, hidden,
// transparent) is left out. Two pieces overlap when their boxes share more than kSlack px both
// across and down (glyph boxes of neighbouring words and lines touch, by design, without
// overlapping). The boxes are swept in order of their tops, so a page of thousands of table
// cells is measured in milliseconds.
//
// Options, set by the page as window.cohexTextOverlapOptions before this script runs:
//   swatches:    a chart legend's colour squares (SVG <rect>s, square, at most 16 px) count as
//                pieces of text, so that a name they cover is found;
//   chart_edges: every SVG <text> whose box runs past its own <svg> is listed under "cut".
// Writes {"width": W, "texts": N, "overlaps": [{"a": ..., "a_box": [l, t, r, b], "b": ...,
// "b_box": ...}], "cut": [{"text": ..., "box": ...}]} as JSON into
// <pre id="cohex-text-overlaps">, for chromium --dump-dom.
(function () {
  var kSlack = 1.5;
  var options = window.cohexTextOverlapOptions || {};

  function cut(r, from) {
    var box = {left: r.left, top: r.top, right: r.right, bottom: r.bottom};
    for (var p = from; p && p !== document.documentElement; p = p.parentElement) {
      var cs = getComputedStyle(p);
      if (p === document.body || (cs.overflowX === 'visible' && cs.overflowY === 'visible')) {
        continue;
      }
      var c = p.getBoundingClientRect();
      box.left = Math.max(box.left, c.left);
      box.top = Math.max(box.top, c.top);
      box.right = Math.min(box.right, c.right);
      box.bottom = Math.min(box.bottom, c.bottom);
    }
    return box.right - box.left > 0 && box.bottom - box.top > 0 ? box : null;
  }

  function hidden(el) {
    if (el.checkVisibility && !el.checkVisibility()) return true;
    var cs = getComputedStyle(el);
    return cs.visibility !== 'visible' || parseFloat(cs.opacity) === 0;
  }

  function box(b) {
    return [b.left, b.top, b.right, b.bottom].map(function (v) { return Math.round(v * 10) / 10; });
  }

  var edges = [];

  function pieces() {
    var out = [];
    var walk = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT), t;
    var skip = 'script,style,title,noscript,select,option,svg,#cohex-text-overlaps';
    while ((t = walk.nextNode())) {
      var el = t.parentElement;
      if (!t.textContent.trim() || el.closest(skip)) continue;
      if (hidden(el)) continue;
      var range = document.createRange();
      range.selectNodeContents(t);
      var rects = range.getClientRects();
      for (var k = 0; k < rects.length; k++) {
        var b = cut(rects[k], el);
        if (b) out.push({text: t.textContent.trim(), box: b, node: t});
      }
    }
    document.querySelectorAll('svg text').forEach(function (el) {
      if (el.parentElement.closest('text') || !el.textContent.trim() || hidden(el)) return;
      var r = el.getBoundingClientRect();
      var b = cut(r, el.parentElement);
      if (!b) return;
      out.push({text: el.textContent.trim(), box: b, node: el});
      var s = el.closest('svg').getBoundingClientRect();
      if (options.chart_edges && (r.left < s.left - 1 || r.right > s.right + 1 ||
                                  r.top < s.top - 1 || r.bottom > s.bottom + 1)) {
        edges.push({text: el.textContent.trim().slice(0, 80), box: box(r)});
      }
    });
    if (options.swatches) {
      document.querySelectorAll('svg rect').forEach(function (rect) {
        var w = rect.getAttribute('width'), h = rect.getAttribute('height');
        if (w !== h || parseFloat(w) > 16 || hidden(rect)) return;
        var b = cut(rect.getBoundingClientRect(), rect.parentElement);
        if (b) out.push({text: 'swatch', box: b, node: rect});
      });
    }
    return out;
  }

  function shared(a, b) {
    var w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
    var h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
    return w > kSlack && h > kSlack;
  }

  function run() {
    var all = pieces(), overlaps = [];
    all.sort(function (a, b) { return a.box.top - b.box.top; });  // stable: page order kept
    for (var i = 0; i < all.length; i++) {
      for (var j = i + 1; j < all.length; j++) {
        if (all[j].box.top >= all[i].box.bottom - kSlack) break;  // and so is every later one
        // Two line fragments of one text node lie on different lines.
        if (all[i].node === all[j].node) continue;
        if (shared(all[i].box, all[j].box)) {
          overlaps.push({a: all[i].text.slice(0, 80), a_box: box(all[i].box),
                         b: all[j].text.slice(0, 80), b_box: box(all[j].box)});
        }
      }
    }
    var pre = document.createElement('pre');
    pre.id = 'cohex-text-overlaps';
    pre.textContent = JSON.stringify({width: document.documentElement.clientWidth,
                                      texts: all.length, overlaps: overlaps, cut: edges});
    document.body.appendChild(pre);
  }

  if (document.readyState === 'complete') run(); else window.addEventListener('load', run);
})();
