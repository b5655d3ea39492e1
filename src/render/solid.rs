//! egui's solid-colour triangles apart from its textured ones, for a cheaper pixel: every
//! filled shape, stroke and anti-aliasing fringe egui tessellates samples the font atlas's white
//! texel ([`egui::epaint::WHITE_UV`], exactly 1), and only glyphs and egui's small discs read the
//! atlas. [`solid_runs`] cuts each font-atlas mesh into runs of consecutive triangles, the
//! solid runs that cover at least [`MIN_SOLID_PIXELS`] drawn with
//! [`egui_wgpu::SOLID_TEXTURE_ID`] (a pipeline that samples nothing), the rest as before. The
//! triangles keep their order, so blending, and so every pixel, is unchanged; on a software
//! rasterizer (lavapipe) a solid pixel skips the texture filter's work (the predictable
//! filter's four texel loads in `render`'s frames), and each run is one more draw call.

use egui::epaint::{ClippedPrimitive, Mesh, Primitive, TextureId, Vertex, WHITE_UV};

/// The area (pixels) a run of solid triangles must cover to get a draw call of its own: a
/// draw call costs lavapipe about what texture-filtering this many pixels does (the panels'
/// fills make it, thin strokes, ticks and fringes do not).
pub const MIN_SOLID_PIXELS: f32 = 2000.0;

/// `prims` (positions in points, `pixels_per_point` pixels each) with every mesh on the font
/// atlas cut into runs of consecutive triangles: each run of solid triangles (all three
/// vertices at [`WHITE_UV`]) covering at least [`MIN_SOLID_PIXELS`] on
/// [`egui_wgpu::SOLID_TEXTURE_ID`], the triangles between them on the font atlas; other
/// primitives as they are.
pub fn solid_runs(prims: &[ClippedPrimitive], pixels_per_point: f32) -> Vec<ClippedPrimitive> {
    let min_area = MIN_SOLID_PIXELS / (pixels_per_point * pixels_per_point).max(f32::EPSILON);
    let mut out = Vec::with_capacity(prims.len());
    for p in prims {
        match &p.primitive {
            Primitive::Mesh(mesh) if mesh.texture_id == TextureId::default() => {
                for run in split(mesh, min_area) {
                    out.push(ClippedPrimitive {
                        clip_rect: p.clip_rect,
                        primitive: Primitive::Mesh(run),
                    });
                }
            }
            _ => out.push(p.clone()),
        }
    }
    out
}

/// The area of a triangle (points²); 0 for a bad index.
fn area(vertices: &[Vertex], tri: &[u32]) -> f32 {
    let p = |k: usize| {
        tri.get(k)
            .and_then(|&i| vertices.get(i as usize))
            .map(|v| v.pos)
    };
    match (p(0), p(1), p(2)) {
        (Some(a), Some(b), Some(c)) => {
            let (u, v) = (b - a, c - a);
            0.5 * (u.x * v.y - u.y * v.x).abs()
        }
        _ => 0.0,
    }
}

/// `mesh`'s triangles in order as meshes of one kind each (solid, covering at least
/// `min_area` points², or on the mesh's texture), each with the vertices its triangles use.
fn split(mesh: &Mesh, min_area: f32) -> Vec<Mesh> {
    let tris: Vec<&[u32]> = mesh.indices.chunks_exact(3).collect();
    let white = |i: u32| {
        mesh.vertices
            .get(i as usize)
            .is_some_and(|v| v.uv == WHITE_UV)
    };
    // Which triangles go to the solid pipeline: the runs of white ones that cover enough.
    let mut solid = vec![false; tris.len()];
    let mut start = 0;
    while start < tris.len() {
        let is_white = |t: &&[u32]| t.iter().all(|&i| white(i));
        let len = tris[start..].iter().take_while(|t| is_white(t)).count();
        if len == 0 {
            start += 1;
            continue;
        }
        let covered: f32 = tris[start..start + len]
            .iter()
            .map(|t| area(&mesh.vertices, t))
            .sum();
        if covered >= min_area {
            solid[start..start + len].fill(true);
        }
        start += len;
    }
    let mut runs: Vec<Mesh> = Vec::new();
    // Where each of `mesh`'s vertices went in the run being built: (run number, index).
    let mut moved: Vec<(usize, u32)> = vec![(usize::MAX, 0); mesh.vertices.len()];
    let mut kind = None;
    for (tri, &is_solid) in tris.iter().zip(&solid) {
        if kind != Some(is_solid) {
            kind = Some(is_solid);
            runs.push(Mesh::with_texture(if is_solid {
                egui_wgpu::SOLID_TEXTURE_ID
            } else {
                mesh.texture_id
            }));
        }
        let n = runs.len() - 1;
        let Some(run) = runs.last_mut() else {
            continue;
        };
        for &i in *tri {
            let Some((slot, v)) = moved.get_mut(i as usize).zip(mesh.vertices.get(i as usize))
            else {
                continue;
            };
            if slot.0 != n {
                *slot = (n, run.vertices.len() as u32);
                run.vertices.push(*v);
            }
            run.indices.push(slot.1);
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::epaint::{Color32, pos2};

    fn vertex(pos: egui::Pos2, uv: egui::Pos2) -> Vertex {
        Vertex {
            pos,
            uv,
            color: Color32::from_gray(pos.x as u8),
        }
    }

    /// The triangles of `prims` in drawing order, as (texture, three vertices).
    fn triangles(prims: &[ClippedPrimitive]) -> Vec<(TextureId, [Vertex; 3])> {
        let mut out = Vec::new();
        for p in prims {
            if let Primitive::Mesh(m) = &p.primitive {
                for t in m.indices.chunks_exact(3) {
                    let v = |k: usize| m.vertices[t[k] as usize];
                    out.push((m.texture_id, [v(0), v(1), v(2)]));
                }
            }
        }
        out
    }

    #[test]
    fn solid_triangles_go_to_the_solid_texture_in_their_order() {
        let glyph = pos2(0.25, 0.5);
        // A zigzag of 100-point triangles; vertices 6 and 7 make a tiny one at the corner.
        let vertices: Vec<Vertex> = (0..8)
            .map(|i| {
                let pos = match i {
                    6 => pos2(1.0, 0.0),
                    7 => pos2(0.0, 1.0),
                    _ => pos2(100.0 * i as f32, 100.0 * (i % 2) as f32),
                };
                vertex(pos, if i == 4 || i == 5 { glyph } else { WHITE_UV })
            })
            .collect();
        // Two large solid triangles, a textured one (sharing vertices 2 and 3 with the solid
        // ones), a solid one too small for a draw call of its own, a textured one, a large
        // solid one.
        let indices = vec![0, 1, 2, 1, 2, 3, 2, 3, 4, 6, 7, 0, 5, 4, 3, 1, 3, 0];
        let mesh = Mesh {
            indices,
            vertices,
            texture_id: TextureId::default(),
        };
        let user = Mesh {
            indices: vec![0, 1, 2],
            vertices: [pos2(0.0, 0.0), pos2(100.0, 0.0), pos2(0.0, 100.0)]
                .map(|p| vertex(p, WHITE_UV))
                .to_vec(),
            texture_id: TextureId::User(3),
        };
        let clip = egui::Rect::from_min_max(pos2(1.0, 2.0), pos2(30.0, 40.0));
        let prims = vec![
            ClippedPrimitive {
                clip_rect: clip,
                primitive: Primitive::Mesh(mesh.clone()),
            },
            ClippedPrimitive {
                clip_rect: clip,
                primitive: Primitive::Mesh(user),
            },
        ];
        let runs = solid_runs(&prims, 1.0);
        // Three runs of the font mesh (solid, textured with the tiny solid triangle, solid),
        // then the user texture's mesh untouched (its uv (0, 0) is its own texel, not white).
        let textures: Vec<TextureId> = runs
            .iter()
            .map(|p| match &p.primitive {
                Primitive::Mesh(m) => m.texture_id,
                Primitive::Callback(_) => TextureId::Managed(99),
            })
            .collect();
        let solid = egui_wgpu::SOLID_TEXTURE_ID;
        assert_eq!(
            textures,
            [solid, TextureId::default(), solid, TextureId::User(3)]
        );
        assert!(runs.iter().all(|p| p.clip_rect == clip));
        // The same triangles with the same vertices in the same order.
        let before = triangles(&prims);
        let after = triangles(&runs);
        assert_eq!(before.len(), after.len());
        let font = TextureId::default();
        let expected = [solid, solid, font, font, font, solid, TextureId::User(3)];
        for (((_, v0), (t1, v1)), want) in before.iter().zip(&after).zip(expected) {
            assert_eq!(v0, v1);
            assert_eq!(*t1, want);
        }
        // At 1/50 pixel per point the large ones are too small as well (100 points are 2
        // pixels): one mesh on the font atlas, then the user texture's.
        let coarse = solid_runs(&prims, 0.02);
        assert_eq!(coarse.len(), 2);
        // Each run holds only the vertices it uses.
        if let Primitive::Mesh(m) = &runs[0].primitive {
            assert_eq!(m.vertices.len(), 4);
        }
    }
}
