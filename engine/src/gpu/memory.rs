//! GPU memory accounting: every texture and buffer the renderer creates is recorded with its
//! size and category, so the figure the benchmarks report is what was allocated, not a formula.

/// What a GPU allocation is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Category {
    /// Light maps (position + id, normal) and their depth buffer.
    LightMaps,
    /// Radiance-map geometry (depth + normal per layer) and its depth buffer.
    RadianceGeometry,
    /// The accumulated radiance of every radiance-map texel.
    Accumulation,
    /// The camera's HDR target and depth buffer.
    Camera,
    /// Meshes, scene tables, the sample pattern and the background map.
    Scene,
}

/// One allocation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Allocation {
    pub category: Category,
    pub label: String,
    pub bytes: u64,
}

/// The renderer's GPU allocations.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MemoryReport {
    pub allocations: Vec<Allocation>,
}

impl MemoryReport {
    pub fn add(&mut self, category: Category, label: &str, bytes: u64) {
        self.allocations.push(Allocation {
            category,
            label: label.to_string(),
            bytes,
        });
    }

    pub fn total(&self) -> u64 {
        self.allocations.iter().map(|a| a.bytes).sum()
    }

    pub fn by_category(&self, category: Category) -> u64 {
        self.allocations
            .iter()
            .filter(|a| a.category == category)
            .map(|a| a.bytes)
            .sum()
    }

    /// The maps of the method (light maps, radiance geometry and accumulation): the figure the
    /// seed's 193 MB at K = 16, W_s = W_l = 512 compares with.
    pub fn maps(&self) -> u64 {
        self.by_category(Category::LightMaps)
            + self.by_category(Category::RadianceGeometry)
            + self.by_category(Category::Accumulation)
    }

    pub fn merge(&mut self, other: MemoryReport) {
        self.allocations.extend(other.allocations);
    }
}

impl std::fmt::Display for MemoryReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
        for c in [
            Category::LightMaps,
            Category::RadianceGeometry,
            Category::Accumulation,
            Category::Camera,
            Category::Scene,
        ] {
            writeln!(f, "{c:?}: {:.2} MiB", mib(self.by_category(c)))?;
        }
        write!(
            f,
            "maps: {:.2} MiB, total: {:.2} MiB",
            mib(self.maps()),
            mib(self.total())
        )
    }
}

/// Bytes per texel of the formats the renderer uses.
pub fn texel_bytes(format: wgpu::TextureFormat) -> u64 {
    format
        .block_copy_size(None)
        .or(match format {
            // Depth formats have no copy size of the whole texel; Depth32Float stores 4 bytes.
            wgpu::TextureFormat::Depth32Float => Some(4),
            _ => None,
        })
        .expect("the renderer only uses uncompressed formats") as u64
}
