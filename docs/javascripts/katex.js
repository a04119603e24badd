// The math of the site, typeset in the browser by the KaTeX bundled in docs/vendor/katex/ (no
// network needed). pymdownx.arithmatex (generic mode) leaves each formula's TeX in an element
// of class "arithmatex": \( ... \) inline (a span), \[ ... \] displayed (a div). Each is
// rendered in place on every page load, instant navigation included (Material's document$),
// and marked data-katex="ok", or "error" (then also logged to the console); tests/test_docs.py
// checks in a browser that every formula is "ok".
(function () {
  "use strict";

  function strip(tex, left, right) {
    return tex.startsWith(left) && tex.endsWith(right)
      ? tex.slice(left.length, tex.length - right.length) : null;
  }

  function render(root) {
    if (typeof katex === "undefined") { return; }
    root.querySelectorAll(".arithmatex:not([data-katex])").forEach(function (el) {
      var raw = el.textContent.trim();
      var inline = strip(raw, "\\(", "\\)");
      var display = strip(raw, "\\[", "\\]");
      var tex = display !== null ? display : (inline !== null ? inline : raw);
      var options = {
        displayMode: display !== null || (inline === null && el.tagName === "DIV"),
        throwOnError: true,  // an unknown command too, which KaTeX would otherwise paint red
        strict: "ignore",
        output: "htmlAndMathml"
      };
      try {
        katex.render(tex, el, options);
        el.dataset.katex = "ok";
      } catch (err) {
        // shown as the TeX in red with KaTeX's message as its tooltip, and reported
        options.throwOnError = false;
        katex.render(tex, el, options);
        el.dataset.katex = "error";
        el.title = String(err.message || err);
        console.error("KaTeX could not typeset " + JSON.stringify(tex) + ": " + el.title);
      }
    });
  }

  if (typeof document$ !== "undefined") {
    document$.subscribe(function () { render(document); });
  } else if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", function () { render(document); });
  } else {
    render(document);
  }
})();
