import { defineConfig } from "vite";

// Built into the Python package (python/floodcrowd/viewer_dist/, package data of
// the wheel), served by `floodcrowd view` next to the run's data (/api/...).
export default defineConfig({
  base: "./",
  build: { outDir: "../python/floodcrowd/viewer_dist", emptyOutDir: true, chunkSizeWarningLimit: 1000 },
});
