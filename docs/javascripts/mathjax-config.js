// MathJax 3 (shipped in the site, javascripts/mathjax/, from the django-static-mathjax package), SVG
// output, on the equations pymdownx.arithmatex marks.
window.MathJax = {
  tex: {inlineMath: [["\\(", "\\)"]], displayMath: [["\\[", "\\]"]], processEscapes: true,
        processEnvironments: true},
  options: {ignoreHtmlClass: ".*|", processHtmlClass: "arithmatex", enableMenu: false},
  svg: {fontCache: "global"},
};
