import { defineConfig } from "vite";

// Built into dist/, served by `floodcrowd view` next to the run's data (/api/...).
export default defineConfig({
  base: "./",
  build: { outDir: "dist", emptyOutDir: true, chunkSizeWarningLimit: 1000 },
});
