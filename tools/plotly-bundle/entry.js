// plotly.js with only the traces the report draws: a third of the full bundle to read, where reading
// the full one is a third of the page's time to draw (docs/performance.md)
var Plotly = require('plotly.js/lib/core');

Plotly.register([require('plotly.js/lib/scatter3d'), require('plotly.js/lib/mesh3d'), require('plotly.js/lib/box')]);

module.exports = Plotly;
