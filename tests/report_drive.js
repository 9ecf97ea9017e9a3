// Drives the report as a reader would: the front page, then Figures, the first figure's
// entry (its caption) and its view button (the image). Each step's visible text is left in
// a data- attribute of <body> for --dump-dom.
function byText(sel, txt) {
  return Array.from(document.querySelectorAll(sel)).find(e => e.textContent.trim() === txt);
}
function note(key, value) { document.body.setAttribute('data-' + key, value); }
function step(delay, fn) { return new Promise(r => setTimeout(() => { fn(); r(); }, delay)); }
(async () => {
  await step(500, () => note('front', document.querySelector('#app').innerText));
  await step(500, () => (byText('a', 'Figures') || byText('a', 'Results')).click());
  await step(500, () => byText('a', FIRST_FIGURE).click());
  await step(500, () => note('caption', document.querySelector('#app').innerText));
  await step(500, () => document.querySelector('a[iconname=eye]').click());
  await step(1000, () => {
    const img = Array.from(document.querySelectorAll('img'))
      .find(i => i.src.startsWith('data:image/png'));
    note('image', img ? img.naturalWidth + 'x' + img.naturalHeight : 'none');
  });
})();
