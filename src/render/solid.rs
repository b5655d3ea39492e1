//! egui's solid-colour triangles apart from its textured ones, for a cheaper pixel: every
//! filled shape, stroke and anti-aliasing fringe egui tessellates samples the font atlas's white
//! texel ([`egui::epaint::WHITE_UV`], exactly 1), and only glyphs and egui's small discs read the
//! atlas. [`solid_runs`] cuts each font-atlas mesh into runs of consecutive triangles of one
//! kind, the solid runs drawn with [`egui_wgpu::SOLID_TEXTURE_ID`] (a pipeline that samples
//! nothing). The triangles keep their order, so blending, and so every pixel, is unchanged;
//! on a software rasterizer (lavapipe) a solid pixel skips the texture filter's work (the
//! predictable filter's four texel loads in `render`'s frames).

use egui::epaint::{ClippedPrimitive, Mesh, Primitive, TextureId, WHITE_UV};

/// `prims` with every mesh on the font atlas cut into runs of consecutive triangles, the solid
/// ones (all three vertices at [`WHITE_UV`]) on [`egui_wgpu::SOLID_TEXTURE_ID`]; other
/// primitives as they are.
pub fn solid_runs(prims: &[ClippedPrimitive]) -> Vec<ClippedPrimitive> {
    let mut out = Vec::with_capacity(prims.len());
    for p in prims {
        match &p.primitive {
            Primitive::Mesh(mesh) if mesh.texture_id == TextureId::default() => {
                for run in split(mesh) {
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

/// `mesh`'s triangles in order as meshes of one kind each (solid or textured), each with the
/// vertices its triangles use.
fn split(mesh: &Mesh) -> Vec<Mesh> {
    let solid = |i: u32| {
        mesh.vertices
            .get(i as usize)
            .is_some_and(|v| v.uv == WHITE_UV)
    };
    let mut runs: Vec<Mesh> = Vec::new();
    // Where each of `mesh`'s vertices went in the run being built: (run number, index).
    let mut moved: Vec<(usize, u32)> = vec![(usize::MAX, 0); mesh.vertices.len()];
    let mut kind = None;
    for tri in mesh.indices.chunks_exact(3) {
        let is_solid = tri.iter().all(|&i| solid(i));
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
        for &i in tri {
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
    use egui::epaint::{Color32, Vertex, pos2};

    fn vertex(x: f32, uv: egui::Pos2) -> Vertex {
        Vertex {
            pos: pos2(x, 0.0),
            uv,
            color: Color32::from_gray(x as u8),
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
        let vertices: Vec<Vertex> = (0..8)
            .map(|i| vertex(i as f32, if i == 4 || i == 5 { glyph } else { WHITE_UV }))
            .collect();
        // solid, solid, textured (shares vertex 2 and 3 with the solid ones), solid again.
        let indices = vec![0, 1, 2, 1, 2, 3, 2, 3, 4, 5, 4, 3, 6, 7, 0];
        let mesh = Mesh {
            indices,
            vertices,
            texture_id: TextureId::default(),
        };
        let user = Mesh {
            indices: vec![0, 1, 2],
            vertices: (0..3).map(|i| vertex(i as f32, WHITE_UV)).collect(),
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
        let runs = solid_runs(&prims);
        // Three runs of the font mesh (solid, textured, solid), then the user texture's mesh
        // untouched (its uv (0, 0) is its own texel, not white).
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
        for ((t0, v0), (t1, v1)) in before.iter().zip(&after) {
            assert_eq!(v0, v1);
            let all_white = v0.iter().all(|v| v.uv == WHITE_UV);
            let expected = if *t0 == TextureId::default() && all_white {
                solid
            } else {
                *t0
            };
            assert_eq!(*t1, expected);
        }
        // Each run holds only the vertices it uses.
        if let Primitive::Mesh(m) = &runs[0].primitive {
            assert_eq!(m.vertices.len(), 4);
        }
    }
}
