// Fills a built viewer page with a data object as `flexframe view` does: node fill_page.js PAGE.html DATA.json OUT.html
'use strict';

// The first occurrence of the placeholder is replaced by the JSON text with every `</`
// written `<\/` (the same in JSON and JavaScript; it keeps a `</script>` inside a string from
// ending the page's script element).

const fs = require('fs');

const PLACEHOLDER = '/*FLEXFRAME_DATA*/null';

if (process.argv.length !== 5) {
  process.stderr.write('usage: node fill_page.js PAGE.html DATA.json OUT.html\n');
  process.exit(2);
}
const [pagePath, dataPath, outPath] = process.argv.slice(2);
const page = fs.readFileSync(pagePath, 'utf8');
const json = fs.readFileSync(dataPath, 'utf8').trim();
JSON.parse(json); // fails here, with the parser's message, on a file that is not JSON

const at = page.indexOf(PLACEHOLDER);
if (at < 0) {
  process.stderr.write(`fill_page.js: ${pagePath} has no ${PLACEHOLDER} placeholder\n`);
  process.exit(1);
}
const escaped = json.replace(/<\//g, '<\\/');
fs.writeFileSync(outPath, page.slice(0, at) + escaped + page.slice(at + PLACEHOLDER.length));
