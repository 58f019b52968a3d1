/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * ThreadSanitizer probe (issue 17 item 4), not a ctest: one sampler object used by two
 * threads at once, as ConsensusReconstruction used it before MeshSampler::voteOn()
 * ("old": setInputCloud + vote on the shared object) and as it does now ("new": voteOn,
 * a copy of the settings per run). The sampler templates are compiled here
 * (PCL_NO_PRECOMPILE) with -fsanitize=thread; the rest of the library links
 * uninstrumented from a Release build. OMP_NUM_THREADS=1 keeps libgomp (not
 * instrumented: TSan cannot see its barriers) out of the picture.
 *
 *   F=build/test/CMakeFiles/test_concurrent_use.dir
 *   c++ -O1 -g -fsanitize=thread -fopenmp -std=c++17 \
 *     $(sed -n 's/CXX_DEFINES = //p' $F/flags.make) \
 *     $(sed -n 's/CXX_INCLUDES = //p' $F/flags.make) test/tsan/shared_sampler_probe.cpp \
 *     -o /tmp/probe $(sed 's/^.*-o test_concurrent_use//;
 * s#\.\./libpcl_consensus.a#build/libpcl_consensus.a#; s#[^ ]*libgtest[^ ]*##g'
 * $F/link.txt) OMP_NUM_THREADS=1 /tmp/probe old   # data races reported, a wrong result
 *   OMP_NUM_THREADS=1 /tmp/probe new   # no data race
 */
// clang-format off
#define PCL_NO_PRECOMPILE
// clang-format on
#include "cloud_generators.h"
#include <cstdio>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <string>
#include <thread>
using namespace pcl_consensus;
using Cloud = pcl::PointCloud<pcl::PointNormal>;
int
main(int argc, char** argv)
{
  const bool old = argc > 1 && std::string(argv[1]) == "old";
  const Cloud::Ptr a = test::evenSphere(3000), b = test::torus(50, 20);
  auto bpa = std::make_shared<BallPivotingSampler<pcl::PointNormal>>();
  bpa->setNumberOfRadii(3);
  auto tsd = std::make_shared<TangentDelaunaySampler<pcl::PointNormal>>();
  tsd->setK(40);
  for (MeshSampler<pcl::PointNormal>::Ptr s : {MeshSampler<pcl::PointNormal>::Ptr(bpa),
                                               MeshSampler<pcl::PointNormal>::Ptr(tsd)}) {
    auto one = [&](const Cloud::Ptr& c, TriangleVotes& v) {
      if (old) { // what ConsensusReconstruction::runStages did before
        s->setInputCloud(c);
        s->setIndices(nullptr);
        s->vote(v, 1);
      } else
        s->voteOn(c, nullptr, v, 1);
    };
    TriangleVotes ra, rb, ca, cb;
    one(a, ra);
    one(b, rb);
    std::thread ta([&] { one(a, ca); });
    std::thread tb([&] { one(b, cb); });
    ta.join();
    tb.join();
    std::printf("%s %s: sequential %zu/%zu candidates, concurrent %zu/%zu -> %s\n",
                old ? "old" : "new", s->getClassName().c_str(), ra.size(), rb.size(),
                ca.size(), cb.size(),
                ra.size() == ca.size() && rb.size() == cb.size() ? "same" : "DIFFERENT");
  }
}
