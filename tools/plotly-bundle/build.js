// plotly.js's own build settings (its esbuild-config.js), minified, on entry.js: `make plotly-bundle`
const esbuild = require('esbuild');
const { environmentPlugin } = require('esbuild-plugin-environment');
const { glsl } = require('esbuild-plugin-glsl');
const InlineCSSPlugin = require('esbuild-plugin-inline-css');
const { version } = require('plotly.js/package.json');

esbuild.build({
    entryPoints: [__dirname + '/entry.js'],
    outfile: __dirname + '/../../python/sarpath/bench/html/plotly-report.min.js',
    format: 'iife',
    globalName: 'Plotly',
    bundle: true,
    minify: true,
    legalComments: 'inline',
    // the page reads the version from this line: it uses the bundle only when plotly.py's plotly.js is the same
    banner: { js: `/* plotly.js v${version} (core, scatter3d, mesh3d, box), MIT license, Plotly, Inc.: tools/plotly-bundle */` },
    plugins: [InlineCSSPlugin(), glsl({ minify: true }), environmentPlugin({ NODE_DEBUG: false })],
    alias: { regl: '@plotly/regl', stream: 'stream-browserify' },
    define: { global: 'window', 'define.amd': 'false' },
    target: 'es2016',
    logLevel: 'warning'
}).catch(() => process.exit(1));
