// Watching a render as it goes (docs/DESIGN.md section 19): the render's loops report each block of
// pixels as it is finished and the front end (pipeline.h) the whole image, to an observer such as a
// live viewer (tev.h). Nothing of the image depends on whether one watches.
#pragma once

#include "mrcs/gather.h"
#include "mrcs/image.h"
#include "mrcs/image_io.h"
#include "mrcs/pixel_blocks.h"

#include <vector>

namespace mrcs {

class RenderObserver {
public:
    virtual ~RenderObserver() = default;
    // Before the method renders: the image's size and the layers known from the start (the gather
    // points' emission and AOVs; none for a method that renders from camera rays).
    virtual void begin(int width, int height, const std::vector<ImageLayer>& layers) = 0;
    // The pixels of `block` are rendered: `rgb` their colours, row by row, emission included, as the
    // image has them before what the method adds to the whole image at its end (bias compensation).
    // Called from the render's worker threads, several at once: thread safe, and quick.
    virtual void block_done(const PixelBlock& block, const std::vector<Color>& rgb) = 0;
    // The whole image as it stands (a progressive pass done, or the render done) and the layers it has
    // (the EXR's; none to update the colour alone). The render's last call is its final image.
    virtual void image_done(const Image& image, const std::vector<ImageLayer>& layers) = 0;
};

// While it lives, the image loops started on this thread (whichever threads then run them) report
// to `observer`; null: to none (a seed study's other estimates, which are not the image). A front
// end that runs renders on threads of their own (Python) gets one observer per render.
class ObserverScope {
public:
    explicit ObserverScope(RenderObserver* observer);
    ~ObserverScope();
    ObserverScope(const ObserverScope&) = delete;
    ObserverScope& operator=(const ObserverScope&) = delete;

private:
    RenderObserver* previous_;
};
// This thread's observer, or null. A loop reads it once, before it shares out its work.
RenderObserver* current_observer();

// Reports gather tile `tile` of `gather` (the whole image's tiles, as make_gather_points makes them)
// from its points' values: each pixel the sum of its points' in gather order plus its emission,
// rounded once, as to_image() makes the image of the sums of sum_per_pixel().
void report_gather_tile(RenderObserver& observer, const GatherPoints& gather, size_t tile,
                        const std::vector<dvec3>& point_values);

}  // namespace mrcs
