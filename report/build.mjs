// Bundles src/viewer.js (with three.js) into one minified IIFE that the
// gough-report crate embeds, ../crates/gough-report/assets/viewer.min.js, and
// copies three.js's licence next to it (assets/THREE-LICENSE). Both files are
// checked in, so building the crate needs no npm.
//
//   npm ci && npm run build      rebuild the assets after editing src/
//   node build.mjs --check       fail if the checked-in assets are stale
import { build } from 'esbuild';
import { existsSync, readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const assets = join(here, '..', 'crates', 'gough-report', 'assets');
const outJs = join(assets, 'viewer.min.js');
const outLicense = join(assets, 'THREE-LICENSE');
const three = join(here, 'node_modules', 'three');
const threeVersion = JSON.parse(readFileSync(join(three, 'package.json'), 'utf8')).version;
const checkOnly = process.argv.includes('--check');

const result = await build({
  entryPoints: [join(here, 'src', 'viewer.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['es2020'],
  legalComments: 'none',
  charset: 'utf8',
  banner: {
    js: `/* gough report viewer; includes three.js ${threeVersion} (MIT licence, copyright three.js authors; see THREE-LICENSE) and the fflate inflater it ships (MIT licence, copyright Arjun Barrett) */`,
  },
  write: false,
  outfile: outJs,
  logLevel: 'warning',
});
let js = result.outputFiles[0].text;
if (!js.endsWith('\n')) js += '\n';
const license = readFileSync(join(three, 'LICENSE'), 'utf8');

// The bundle is inlined into an HTML <script>: it must not close it early nor
// open an HTML comment, and it must not load anything.
const problems = [];
if (/<\/script/i.test(js)) problems.push('contains "</script"');
if (/<!--/.test(js)) problems.push('contains "<!--"');
if (/\bimport\s*\(/.test(js)) problems.push('contains a dynamic import()');
if (/https?:\/\/(?!www\.w3\.org\/)/.test(js)) problems.push('contains a URL other than an XML namespace');
if (problems.length) {
  console.error(`viewer.min.js ${problems.join(', ')}`);
  process.exit(1);
}

const rel = (p) => p.slice(join(here, '..').length + 1);
if (checkOnly) {
  const stale = [
    [outJs, js],
    [outLicense, license],
  ].filter(([p, text]) => !existsSync(p) || readFileSync(p, 'utf8') !== text);
  if (stale.length) {
    console.error(`stale: ${stale.map(([p]) => rel(p)).join(', ')}; run "npm run build" in report/ and commit the result`);
    process.exit(1);
  }
  console.log(`${rel(outJs)} is up to date (${js.length} bytes, three ${threeVersion})`);
} else {
  mkdirSync(assets, { recursive: true });
  writeFileSync(outJs, js);
  writeFileSync(outLicense, license);
  console.log(`wrote ${rel(outJs)} (${js.length} bytes, three ${threeVersion}) and ${rel(outLicense)}`);
}
