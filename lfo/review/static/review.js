// lfo review: keyboard shortcuts, the comment rule and time on page. No libraries.
(function () {
  "use strict";
  var t0 = performance.now();
  var form = document.getElementById("answer");
  var videos = Array.prototype.slice.call(document.querySelectorAll("video.clip"));

  function typing(el) {
    if (!el) return false;
    var tag = el.tagName;
    return tag === "TEXTAREA" || tag === "SELECT" || (tag === "INPUT" && el.type === "text");
  }
  function togglePlay() {
    var paused = videos.length && videos[0].paused;
    videos.forEach(function (v) { if (paused) { v.play(); } else { v.pause(); } });
  }
  function replay() { videos.forEach(function (v) { v.currentTime = 0; v.play(); }); }
  function clickKey(k) {
    var b = form && form.querySelector('[data-key="' + k + '"]');
    if (b) { b.click(); return true; }
    return false;
  }

  // Invitation links carry the name and code (or the experimenter's token) in the fragment, which
  // the browser never sends to the server: fill the form from it, then drop it from the address bar.
  var signin = document.getElementById("signin") || document.getElementById("experimenter");
  if (signin && location.hash.length > 1) {
    var params = new URLSearchParams(location.hash.slice(1));
    ["name", "code", "token"].forEach(function (k) {
      var input = signin.querySelector('input[name="' + k + '"]');
      if (input && params.get(k)) input.value = params.get(k);
    });
    history.replaceState(null, "", location.pathname + location.search);
  }

  // Home page: number keys open an experiment.
  if (!form) {
    document.addEventListener("keydown", function (e) {
      if (typing(document.activeElement) || e.ctrlKey || e.altKey || e.metaKey) return;
      var link = document.querySelector('.experiments a[accesskey="' + e.key + '"]');
      if (link) { e.preventDefault(); link.click(); }
    });
    return;
  }

  var submitting = false;
  form.addEventListener("submit", function (e) {
    if (submitting) { e.preventDefault(); return; }
    submitting = true;
    var s = form.querySelector('input[name="seconds"]');
    if (s) s.value = ((performance.now() - t0) / 1000).toFixed(2);
  });

  var kind = form.dataset.kind;
  if (kind === "grade") {
    var comment = document.getElementById("comment");
    var lo = parseInt(form.dataset.commentMin, 10), hi = parseInt(form.dataset.commentMax, 10);
    var radios = Array.prototype.slice.call(form.querySelectorAll('input[name="grade"]'));
    var current = function () { var r = form.querySelector('input[name="grade"]:checked'); return r ? parseInt(r.value, 10) : null; };
    var update = function () {
      var g = current();
      comment.required = g !== null && g >= lo && g <= hi;
    };
    var setGrade = function (g) {
      g = Math.max(0, Math.min(10, g));
      radios[g].checked = true;
      radios[g].focus();
      update();
    };
    radios.forEach(function (r) { r.addEventListener("change", update); });
    update();
    var select = document.getElementById("wrong_step");
    var markNow = function () {
      if (!select || !videos.length) return;
      var t = videos[0].currentTime;
      for (var i = 1; i < select.options.length; i++) {
        var o = select.options[i];
        if (t <= parseFloat(o.dataset.end) + 1e-3 || i === select.options.length - 1) { select.selectedIndex = i; break; }
      }
    };
    var mark = document.getElementById("mark-now");
    if (mark) mark.addEventListener("click", markNow);
    document.addEventListener("keyup", function (e) {
      if (e.key === "c" && !typing(document.activeElement) && !e.ctrlKey && !e.altKey && !e.metaKey) comment.focus();
    });
    document.addEventListener("keydown", function (e) {
      var el = document.activeElement;
      if (el === comment && e.key === "Enter" && (e.ctrlKey || e.metaKey)) { e.preventDefault(); form.requestSubmit(); return; }
      if (e.key === "Escape" && typing(el)) { el.blur(); return; }
      if (typing(el) || e.ctrlKey || e.altKey || e.metaKey) return;
      var g = current();
      if (/^[0-9]$/.test(e.key)) { e.preventDefault(); setGrade(parseInt(e.key, 10)); }
      else if (e.key === "t") { e.preventDefault(); setGrade(10); }
      else if (e.key === "ArrowRight" || e.key === "ArrowUp") { e.preventDefault(); setGrade(g === null ? 5 : g + 1); }
      else if (e.key === "ArrowLeft" || e.key === "ArrowDown") { e.preventDefault(); setGrade(g === null ? 5 : g - 1); }
      else if (e.key === "c") { e.preventDefault(); }  // focus on keyup, so the "c" is not typed
      else if (e.key === "m") { e.preventDefault(); markNow(); }
      else if (e.key === " ") { e.preventDefault(); togglePlay(); }
      else if (e.key === "r") { e.preventDefault(); replay(); }
      else if (e.key === "Enter") { e.preventDefault(); form.requestSubmit(); }
    });
  } else {
    document.addEventListener("keydown", function (e) {
      if (typing(document.activeElement) || e.ctrlKey || e.altKey || e.metaKey) return;
      var key = e.key;
      if (kind === "ab" && key === "ArrowLeft") key = "1";
      if (kind === "ab" && key === "ArrowRight") key = "2";
      if (/^[1-9]$/.test(key) && clickKey(key)) { e.preventDefault(); }
      else if (e.key === " ") { e.preventDefault(); togglePlay(); }
      else if (e.key === "r") { e.preventDefault(); replay(); }
    });
  }
})();
