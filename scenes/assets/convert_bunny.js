// Writes bunny.obj from the npm registry's `bunny` package (1.0.1, kept in bunny-npm/):
//   node scenes/assets/convert_bunny.js > scenes/assets/bunny.obj
const b = require('./bunny-npm');
const out = ['# The Stanford bunny (Stanford 3D Scanning Repository), as the npm package bunny 1.0.1',
  '# holds it (bunny-npm/; by Mikola Lysenko, "Public Domain"): ' + b.positions.length + ' vertices, ' + b.cells.length + ' triangles, y up.',
  '# Converted by scenes/assets/convert_bunny.js; not edited by hand.'];
for (const p of b.positions) out.push('v ' + p.join(' '));
for (const c of b.cells) out.push('f ' + c.map(i => i + 1).join(' '));
console.log(out.join('\n'));
