// The math of the site, typeset in the browser by the KaTeX bundled in docs/vendor/katex/ (no
// network needed). pymdownx.arithmatex (generic mode) leaves each formula's TeX in an element
// of class "arithmatex": \( ... \) inline (a span), \[ ... \] displayed (a div). Each is
// rendered in place on every page load, instant navigation included (Material's document$).
(function () {
  "use strict";

  function strip(tex, left, right) {
    return tex.startsWith(left) && tex.endsWith(right)
      ? tex.slice(left.length, tex.length - right.length) : null;
  }

  function render(root) {
    if (typeof katex === "undefined") { return; }
    root.querySelectorAll(".arithmatex").forEach(function (el) {
      if (el.querySelector(".katex")) { return; }  // already typeset
      var raw = el.textContent.trim();
      var inline = strip(raw, "\\(", "\\)");
      var display = strip(raw, "\\[", "\\]");
      var tex = display !== null ? display : (inline !== null ? inline : raw);
      // an error shows the TeX in red with KaTeX's message as its tooltip, not a blank
      katex.render(tex, el, {
        displayMode: display !== null || (inline === null && el.tagName === "DIV"),
        throwOnError: false,
        strict: "ignore",
        output: "htmlAndMathml"
      });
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
